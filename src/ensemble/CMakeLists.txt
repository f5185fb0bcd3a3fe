crackle_library(crackle_ensemble)
target_link_libraries(crackle_ensemble PUBLIC crackle_io crackle_scene nlohmann_json::nlohmann_json PRIVATE fmt::fmt MPI::MPI_C)
