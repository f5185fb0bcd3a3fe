# The real-ParaView test (issue 21): Debian 12's ParaView 5.11, unpacked beside the build's VTK by
# tests/paraview/setup.sh, opens the demo run and the paper-size specimen (run_check.sh).
# Skipped (exit 77) where that prefix was not made; .ci/test makes it and requires the test.
add_test(NAME ParaView.RealParaViewReadsEveryOutput
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_check.sh ${CRACKLE_EXE} ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(ParaView.RealParaViewReadsEveryOutput PROPERTIES
  LABELS paraview SKIP_RETURN_CODE 77 TIMEOUT 900 PROCESSORS 2)
