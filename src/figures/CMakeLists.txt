# The C++ side of the figures (issue 19: moved from src/app): where the scripts are and which
# Python runs them (scripts), every figure of a sweep for `crackle figures` (sweep_figures) and the
# plot of `crackle fit --plot` (fit_plot). The scripts themselves (*.py) only draw; each is a child
# process started through src/ensemble's one spawn helper.
crackle_library(crackle_figures)
target_link_libraries(crackle_figures PUBLIC crackle_pipeline crackle_fit
  PRIVATE crackle_ensemble crackle_io crackle_scene fmt::fmt nlohmann_json::nlohmann_json)
