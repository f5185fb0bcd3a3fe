crackle_test(test_cli LABEL scene SOURCES test_cli.cpp LIBS crackle_io nlohmann_json::nlohmann_json VTK::IOXML VTK::CommonDataModel)
target_compile_definitions(test_cli PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_cli crackle)
