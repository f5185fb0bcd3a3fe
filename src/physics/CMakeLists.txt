crackle_library(crackle_physics)
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(crackle_physics PUBLIC crackle_model crackle_geometry OpenMP::OpenMP_CXX
  PRIVATE fmt::fmt)
