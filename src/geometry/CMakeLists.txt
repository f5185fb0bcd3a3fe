crackle_library(crackle_geometry)
target_link_libraries(crackle_geometry PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL)
