crackle_library(crackle_scene)
target_link_libraries(crackle_scene PRIVATE PkgConfig::TOMLPP fmt::fmt)
