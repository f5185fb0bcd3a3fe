# Force laws of src/physics.
crackle_test(beam_law_test LABEL unit SOURCES beam_law_test.cpp LIBS crackle_physics)
crackle_test(beam_batch_test LABEL unit SOURCES beam_batch_test.cpp LIBS crackle_physics)
crackle_test(contact_law_test LABEL unit SOURCES contact_law_test.cpp LIBS crackle_physics)
# Tests are held to the same warnings as the libraries.
foreach(t beam_law_test beam_batch_test contact_law_test)
  target_link_libraries(${t} PRIVATE crackle_warnings)
endforeach()

# The World: integrators, the step, physics against theory, the quasi-static driver.
crackle_test(test_world LABEL unit SOURCES test_integrator.cpp test_world.cpp LIBS crackle_physics crackle_model)
# Physics against theory and the determinism hash: seconds each.
crackle_test(test_world_validation LABEL scene SOURCES test_validation.cpp LIBS crackle_physics crackle_model)
target_link_libraries(test_world_validation PRIVATE crackle_warnings)
# The O(1) overlap of neighbours and the AVX2 contact kernel against the clipper and CGAL's exact intersection.
crackle_test(test_neighbour_overlap LABEL unit SOURCES test_neighbour_overlap.cpp LIBS crackle_geometry crackle_physics crackle_model crackle_scene CGAL::CGAL)
target_link_libraries(test_neighbour_overlap PRIVATE crackle_warnings)
# The equilibrium solver and the quasi-static driver (issue 16): seconds.
crackle_test(test_quasi_static LABEL unit SOURCES test_quasi_static.cpp LIBS crackle_physics crackle_model crackle_scene crackle_analysis)
target_link_libraries(test_quasi_static PRIVATE crackle_warnings)
# The shared-edge overlap model of bonded neighbours against the exact clipping (issue 20).
crackle_test(test_shared_edge LABEL unit SOURCES test_shared_edge.cpp LIBS crackle_geometry crackle_physics crackle_model crackle_scene)
target_link_libraries(test_shared_edge PRIVATE crackle_warnings)
