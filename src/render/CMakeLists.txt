crackle_library(crackle_render)
target_link_libraries(crackle_render PUBLIC crackle_model
  PRIVATE fmt::fmt ${VTK_LIBRARIES} OpenGL::EGL)
target_compile_definitions(crackle_render PRIVATE CRACKLE_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")
vtk_module_autoinit(TARGETS crackle_render MODULES ${VTK_LIBRARIES})
