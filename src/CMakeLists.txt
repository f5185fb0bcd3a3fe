# Libraries by concern. The core (geometry, scene, model, physics, analysis) links no VTK;
# io links only VTK's data model and XML writers; render is the only user of VTK rendering.
function(crackle_library name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(${name} STATIC ${_src} ${PROJECT_SOURCE_DIR}/cmake/empty.cpp)
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE crackle_warnings PUBLIC crackle_fp)
endfunction()

add_subdirectory(geometry)
add_subdirectory(scene)
add_subdirectory(model)
add_subdirectory(physics)
add_subdirectory(io)
add_subdirectory(analysis)
add_subdirectory(render)
add_subdirectory(ensemble)
add_subdirectory(app)
