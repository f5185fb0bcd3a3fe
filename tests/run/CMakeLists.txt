# The run library (src/run): runs through run::execute in the test process (no child processes):
# the output folder and summary, the stop on SIGTERM and the resume from its checkpoint, bad input.
crackle_test(test_run LABEL scene
  SOURCES test_run.cpp
  LIBS crackle_run crackle_io crackle_scene nlohmann_json::nlohmann_json)
target_link_libraries(test_run PRIVATE crackle_warnings)
