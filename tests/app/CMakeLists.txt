# The commands through the executable: crackle_command_test(name LABEL label SOURCES ... LIBS ...)
# is a crackle_test that knows CRACKLE_EXE, is built after crackle, and has the libraries' warnings.
function(crackle_command_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS" ${ARGN})
  crackle_test(${name} LABEL ${T_LABEL} SOURCES ${T_SOURCES} LIBS ${T_LIBS})
  target_link_libraries(${name} PRIVATE crackle_warnings)
  target_compile_definitions(${name} PRIVATE CRACKLE_EXE="$<TARGET_FILE:crackle>")
  add_dependencies(${name} crackle)
endfunction()

crackle_command_test(test_cli LABEL scene SOURCES test_cli.cpp LIBS crackle_io nlohmann_json::nlohmann_json VTK::IOXML VTK::CommonDataModel)
crackle_command_test(test_interrupt LABEL scene SOURCES test_interrupt.cpp LIBS nlohmann_json::nlohmann_json)
crackle_command_test(test_resume LABEL scene SOURCES test_resume.cpp LIBS nlohmann_json::nlohmann_json)
crackle_command_test(test_mpi_sweep LABEL scene SOURCES test_mpi_sweep.cpp LIBS nlohmann_json::nlohmann_json)
crackle_command_test(test_qs_robustness LABEL physics SOURCES test_qs_robustness.cpp LIBS nlohmann_json::nlohmann_json)
# The sweep, analyze and figures commands, on synthetic run folders.
crackle_command_test(app_analysis_commands_test LABEL scene SOURCES test_commands.cpp
  LIBS crackle_analysis crackle_scene nlohmann_json::nlohmann_json fmt::fmt)
# The physics checks of .ci/figures fail on a control ensemble without disorder (issue 17).
crackle_command_test(app_physics_checks_test LABEL physics SOURCES test_physics_checks.cpp)
# crackle render DIR: the VTU read-back (io::read_snapshot) and the command end to end.
crackle_command_test(test_render_cli LABEL scene SOURCES test_render_cli.cpp
  LIBS crackle_io crackle_render crackle_model crackle_scene VTK::IOImage VTK::CommonDataModel)
# crackle fit FILE (issue 22): table, JSON, plot, bad input, and agreement with crackle analyze.
crackle_command_test(app_fit_test LABEL unit SOURCES test_fit_cli.cpp
  LIBS crackle_analysis crackle_scene nlohmann_json::nlohmann_json fmt::fmt)
