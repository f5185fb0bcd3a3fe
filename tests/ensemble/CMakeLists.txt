crackle_test(test_process_pool LABEL unit SOURCES test_process_pool.cpp LIBS crackle_ensemble)
crackle_test(test_plan LABEL unit SOURCES test_plan.cpp LIBS crackle_ensemble)
