crackle_test(test_process_pool LABEL unit SOURCES test_process_pool.cpp LIBS crackle_ensemble)
crackle_test(test_plan LABEL unit SOURCES test_plan.cpp LIBS crackle_ensemble)
# prepare_sweep only: a test never calls run_sweep or execute (their children are /proc/self/exe).
crackle_test(test_sweep LABEL unit SOURCES test_sweep.cpp LIBS crackle_ensemble crackle_scene)
