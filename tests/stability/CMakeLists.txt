# The stability suite of issue 6: every scene of scenes/hard/ run through the World API with
# physical sanity checks. CTest label `stability` (ctest -L stability).
crackle_test(test_stability LABEL stability SOURCES test_stability.cpp LIBS crackle_physics crackle_model crackle_scene)
target_link_libraries(test_stability PRIVATE crackle_warnings)
