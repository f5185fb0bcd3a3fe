# The analysis pipeline (src/analysis/pipeline) on synthetic run folders; the sweep, analyze and
# figures commands through the executable.
crackle_test(app_analysis_pipeline_test LABEL unit
  SOURCES test_pipeline.cpp
  LIBS crackle_pipeline nlohmann_json::nlohmann_json fmt::fmt)
target_link_libraries(app_analysis_pipeline_test PRIVATE crackle_warnings)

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
