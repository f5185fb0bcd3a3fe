file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT _src)
  return()
endif()
add_executable(crackle ${_src})
target_include_directories(crackle PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(crackle PRIVATE crackle_warnings crackle_fp crackle_scene crackle_model
  crackle_physics crackle_io crackle_run crackle_ensemble crackle_accuracy crackle_analysis crackle_pipeline crackle_fit crackle_figures crackle_bench crackle_render CLI11::CLI11 fmt::fmt spdlog::spdlog
  nlohmann_json::nlohmann_json MPI::MPI_C)
