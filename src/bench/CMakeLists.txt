# The throughput of the World that `crackle bench` measures (issue 19: moved from src/app): bars
# of a given number of polygons, timed per thread count and phase of the step, the summary against
# issue 3's targets and the CSV.
crackle_library(crackle_bench)
target_link_libraries(crackle_bench PUBLIC crackle_physics crackle_model crackle_scene PRIVATE fmt::fmt)
