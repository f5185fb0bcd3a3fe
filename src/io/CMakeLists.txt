crackle_library(crackle_io)
target_link_libraries(crackle_io PUBLIC crackle_model nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
# The build's identity for checkpoints (io/checkpoint.cpp), regenerated at every build.
set(_build_id ${CMAKE_CURRENT_BINARY_DIR}/generated/crackle_build_id.hpp)
add_custom_target(crackle_build_id
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${_build_id} -DVERSION=${PROJECT_VERSION}
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID}-${CMAKE_CXX_COMPILER_VERSION}" -P ${PROJECT_SOURCE_DIR}/cmake/build_id.cmake
  BYPRODUCTS ${_build_id}
  COMMENT "build id for checkpoints")
add_dependencies(crackle_io crackle_build_id)
target_include_directories(crackle_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
