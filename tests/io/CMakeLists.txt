# VTK XML output (src/io/vtk_*): read back with VTK's own readers; the ParaView script runs
# against a stand-in paraview.simple (fake_paraview/), since CI has no ParaView.
crackle_test(test_io_vtk LABEL unit
  SOURCES test_vtk_specimen.cpp test_vtk_series.cpp test_vtk_paraview.cpp
  LIBS crackle_io crackle_model VTK::IOXML VTK::IOXMLParser VTK::CommonDataModel
       nlohmann_json::nlohmann_json)
target_link_libraries(test_io_vtk PRIVATE crackle_warnings)

# The script's colour stops and the frames' eps_range against the renderer's originals.
# Apart from test_io_vtk so that io's own tests never wait for (or break with) render.
if(TARGET crackle_render)
  crackle_test(test_io_vtk_colours LABEL unit
    SOURCES test_vtk_paraview_colours.cpp
    LIBS crackle_io crackle_model crackle_render VTK::IOXML VTK::CommonDataModel)
  target_link_libraries(test_io_vtk_colours PRIVATE crackle_warnings)
endif()
