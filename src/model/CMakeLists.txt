crackle_library(crackle_model)
target_link_libraries(crackle_model PUBLIC crackle_geometry crackle_scene PRIVATE CGAL::CGAL fmt::fmt)
