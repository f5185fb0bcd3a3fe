crackle_test(test_specimen LABEL unit SOURCES test_specimen.cpp LIBS crackle_model)
