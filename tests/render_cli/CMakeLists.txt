# crackle render DIR: the VTU read-back (io::read_snapshot) and the command end to end.
crackle_test(test_render_cli LABEL scene SOURCES test_render_cli.cpp
  LIBS crackle_io crackle_render crackle_model crackle_scene VTK::IOImage VTK::CommonDataModel)
target_link_libraries(test_render_cli PRIVATE crackle_warnings)
target_compile_definitions(test_render_cli PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_render_cli crackle)
