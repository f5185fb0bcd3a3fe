crackle_test(test_cli LABEL scene SOURCES test_cli.cpp LIBS crackle_io nlohmann_json::nlohmann_json VTK::IOXML VTK::CommonDataModel)
target_compile_definitions(test_cli PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_cli crackle)
crackle_test(test_interrupt LABEL scene SOURCES test_interrupt.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_interrupt PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_interrupt crackle)
crackle_test(test_resume LABEL scene SOURCES test_resume.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_resume PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_resume crackle)
crackle_test(test_mpi_sweep LABEL scene SOURCES test_mpi_sweep.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_mpi_sweep PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_mpi_sweep crackle)
crackle_test(test_qs_robustness LABEL physics SOURCES test_qs_robustness.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(test_qs_robustness PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_qs_robustness crackle)
# The sweep, analyze and figures commands through the executable, on synthetic run folders.
crackle_test(app_analysis_commands_test LABEL scene
  SOURCES test_commands.cpp
  LIBS crackle_analysis crackle_scene nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(app_analysis_commands_test PRIVATE crackle_warnings)
target_compile_definitions(app_analysis_commands_test PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(app_analysis_commands_test crackle)

# The physics checks of .ci/figures fail on a control ensemble without disorder (issue 17).
crackle_test(app_physics_checks_test LABEL physics
  SOURCES test_physics_checks.cpp)
target_link_libraries(app_physics_checks_test PRIVATE crackle_warnings)
target_compile_definitions(app_physics_checks_test PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(app_physics_checks_test crackle)

# crackle render DIR: the VTU read-back (io::read_snapshot) and the command end to end.
crackle_test(test_render_cli LABEL scene SOURCES test_render_cli.cpp
  LIBS crackle_io crackle_render crackle_model crackle_scene VTK::IOImage VTK::CommonDataModel)
target_link_libraries(test_render_cli PRIVATE crackle_warnings)
target_compile_definitions(test_render_cli PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
add_dependencies(test_render_cli crackle)
