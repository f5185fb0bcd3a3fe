# `crackle fit`'s library (src/analysis/fit): the laws and samplers, input and bad data, the
# reference tables (CSN 2009 Table 6.1, plfit's files, Debian's plfit binary) and the coverage of
# the bootstrap errors. The p-value and coverage tests are the long ones (label statistics).
crackle_test(analysis_fit_test LABEL unit
  SOURCES test_models.cpp test_dataset.cpp
  LIBS crackle_fit)
target_link_libraries(analysis_fit_test PRIVATE crackle_warnings)

crackle_test(analysis_fit_reference_test LABEL statistics
  SOURCES test_reference.cpp test_plfit_binary.cpp
  LIBS crackle_fit)
target_link_libraries(analysis_fit_reference_test PRIVATE crackle_warnings)

crackle_test(analysis_fit_coverage_test LABEL statistics
  SOURCES test_coverage.cpp
  LIBS crackle_fit)
target_link_libraries(analysis_fit_coverage_test PRIVATE crackle_warnings)
