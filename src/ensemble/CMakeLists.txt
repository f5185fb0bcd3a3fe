crackle_library(crackle_ensemble)
target_link_libraries(crackle_ensemble PUBLIC crackle_io PRIVATE fmt::fmt)
