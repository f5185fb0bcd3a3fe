crackle_library(crackle_render)
target_link_libraries(crackle_render PUBLIC crackle_model
  PRIVATE fmt::fmt ${VTK_LIBRARIES} VTK::IOImage VTK::glew OpenGL::EGL OpenGL::OpenGL)
vtk_module_autoinit(TARGETS crackle_render MODULES ${VTK_LIBRARIES})

# GLSL files are embedded at build time (render/shaders.cpp reads the generated header);
# the environment variable CRACKLE_SHADER_DIR can point at a directory to load them from
# instead while editing shaders.
file(GLOB _crackle_shaders CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(_crackle_shader_header ${CMAKE_CURRENT_BINARY_DIR}/generated/render/embedded_shaders.hpp)
add_custom_command(OUTPUT ${_crackle_shader_header}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_crackle_shader_header} "-DSHADERS=${_crackle_shaders}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${_crackle_shaders} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders/*.glsl" VERBATIM)
target_sources(crackle_render PRIVATE ${_crackle_shader_header})
target_include_directories(crackle_render PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
