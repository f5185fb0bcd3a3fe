# The accuracy study's logic (src/accuracy) as pure functions on synthetic runs.
crackle_test(test_accuracy LABEL unit
  SOURCES test_accuracy.cpp
  LIBS crackle_accuracy nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(test_accuracy PRIVATE crackle_warnings)
