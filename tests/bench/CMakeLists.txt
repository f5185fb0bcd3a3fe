# The World's throughput bench (src/bench) in process, on a bar of about a hundred polygons.
crackle_test(test_bench LABEL unit SOURCES test_bench.cpp LIBS crackle_bench)
target_link_libraries(test_bench PRIVATE crackle_warnings)
