# One run of the model (issue 19: moved from src/app/cmd_run.cpp): the run loop over the World
# and the quasi-static driver, the logs written as it goes, VTU and rendered frames, checkpoints
# and resume, the stop on SIGINT/SIGTERM, summary.json and the DIR.partial → DIR rename.
crackle_library(crackle_run)
target_link_libraries(crackle_run PUBLIC crackle_io crackle_scene crackle_model nlohmann_json::nlohmann_json
  PRIVATE crackle_physics crackle_render crackle_analysis crackle_ensemble fmt::fmt)
