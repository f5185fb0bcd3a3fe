# Stand-in for ParaView's Python package, for tests/io/test_vtk_paraview.cpp only: CI cannot
# install ParaView next to libvtk9-dev (docs/paraview.md). It accepts the calls that
# open_in_paraview.py makes and prints the ones a test checks.
