# The accuracy study's logic (src/accuracy) as pure functions on synthetic runs, and what the
# launch prepares before anything runs (prepare_study; never run_study, whose children are
# /proc/self/exe).
crackle_test(test_accuracy LABEL unit
  SOURCES test_accuracy.cpp test_launch.cpp
  LIBS crackle_accuracy nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(test_accuracy PRIVATE crackle_warnings)
