crackle_library(crackle_analysis)
target_link_libraries(crackle_analysis PUBLIC crackle_model nlohmann_json::nlohmann_json PRIVATE fmt::fmt Eigen3::Eigen)
