crackle_test(analysis_events_test LABEL unit
  SOURCES test_events_io.cpp test_bursts.cpp test_force_peak.cpp test_crack_tip.cpp
  LIBS crackle_analysis)
target_link_libraries(analysis_events_test PRIVATE crackle_warnings)

crackle_test(analysis_stats_test LABEL unit
  SOURCES test_histogram.cpp test_special.cpp test_fit_clauset.cpp test_plfit_oracle.cpp
  LIBS crackle_analysis)
target_link_libraries(analysis_stats_test PRIVATE crackle_warnings)

crackle_test(analysis_synthetic_test LABEL unit
  SOURCES test_fit_synthetic.cpp test_fbm.cpp
  LIBS crackle_analysis)
target_link_libraries(analysis_synthetic_test PRIVATE crackle_warnings)

crackle_test(analysis_collapse_test LABEL unit
  SOURCES test_collapse.cpp
  LIBS crackle_analysis)
target_link_libraries(analysis_collapse_test PRIVATE crackle_warnings)

add_subdirectory(pipeline)
add_subdirectory(fit)
