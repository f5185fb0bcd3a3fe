# src/geometry: polygons, and the convex clipping the contacts rest on (against CGAL's exact intersection).
crackle_test(convex_test LABEL unit SOURCES convex_test.cpp LIBS crackle_geometry CGAL::CGAL)
target_link_libraries(convex_test PRIVATE crackle_warnings)
crackle_test(test_polygon LABEL unit SOURCES test_polygon.cpp LIBS crackle_geometry)
