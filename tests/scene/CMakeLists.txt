crackle_test(test_scene LABEL unit SOURCES test_scene.cpp LIBS crackle_scene)
