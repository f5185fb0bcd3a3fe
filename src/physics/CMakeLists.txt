crackle_library(crackle_physics)
target_link_libraries(crackle_physics PUBLIC crackle_model crackle_geometry Threads::Threads PRIVATE fmt::fmt)
