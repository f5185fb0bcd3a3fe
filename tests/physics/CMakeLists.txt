# Force laws of src/physics and the contact geometry they rest on (src/geometry/convex).
crackle_test(beam_law_test LABEL unit SOURCES beam_law_test.cpp LIBS crackle_physics)
crackle_test(beam_batch_test LABEL unit SOURCES beam_batch_test.cpp LIBS crackle_physics)
crackle_test(convex_test LABEL unit SOURCES convex_test.cpp LIBS crackle_geometry CGAL::CGAL)
crackle_test(contact_law_test LABEL unit SOURCES contact_law_test.cpp LIBS crackle_physics)
# Tests are held to the same warnings as the libraries.
foreach(t beam_law_test beam_batch_test convex_test contact_law_test)
  target_link_libraries(${t} PRIVATE crackle_warnings)
endforeach()
