# The accuracy-versus-cost study of `crackle accuracy` (issue 6; a library since issue 19): its
# plan (settings × seeds, each a set of scene overrides), the observables of one run, the
# analysis against the reference with the seed scatter (study.cpp), the study folder: the runs
# still to do and the report (report.cpp), and the launch: the runs through src/ensemble, the
# report and the figure through src/figures (launch.cpp, accuracy::run_study).
crackle_library(crackle_accuracy)
target_link_libraries(crackle_accuracy PUBLIC crackle_analysis crackle_scene crackle_physics nlohmann_json::nlohmann_json PRIVATE crackle_io crackle_ensemble crackle_figures fmt::fmt)
