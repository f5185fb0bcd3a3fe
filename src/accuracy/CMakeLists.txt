# The accuracy-versus-cost study of `crackle accuracy` (issue 6; a library since issue 19): its
# plan (settings × seeds, each a set of scene overrides), the observables of one run, and the
# analysis against the reference with the seed scatter. The runs go through src/ensemble.
crackle_library(crackle_accuracy)
target_link_libraries(crackle_accuracy PUBLIC crackle_analysis crackle_scene crackle_physics nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
