# The analysis pipeline of `crackle analyze` (issue 19: moved from src/app), split by job: run
# loading (run_data), strata and pools (strata.hpp), fits with bootstrap (fits, cutoff_quad), the
# tidy tables (tables.hpp), the analysis (pipeline) and the validation markdown.
crackle_library(crackle_pipeline)
target_link_libraries(crackle_pipeline PUBLIC crackle_analysis crackle_scene nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
