crackle_test(test_world LABEL unit SOURCES test_integrator.cpp test_world.cpp LIBS crackle_physics crackle_model)
