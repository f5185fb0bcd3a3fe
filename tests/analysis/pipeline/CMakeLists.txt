# The analysis pipeline (src/analysis/pipeline) on synthetic run folders.
crackle_test(app_analysis_pipeline_test LABEL unit
  SOURCES test_pipeline.cpp
  LIBS crackle_pipeline nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(app_analysis_pipeline_test PRIVATE crackle_warnings)

