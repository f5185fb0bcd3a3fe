# The accuracy study's logic (src/app/accuracy_study.cpp) as pure functions on synthetic runs.
crackle_test(test_accuracy LABEL unit
  SOURCES test_accuracy.cpp ${PROJECT_SOURCE_DIR}/src/app/accuracy_study.cpp
  LIBS crackle_analysis crackle_scene crackle_physics nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(test_accuracy PRIVATE crackle_warnings)
