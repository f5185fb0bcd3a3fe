# The figure scripts' own checks (src/figures/common.py).
add_test(NAME Figures.LegendsAndInsetsThatCoverDataAreFound
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_covered.py ${PROJECT_SOURCE_DIR}/src/figures)
set_tests_properties(Figures.LegendsAndInsetsThatCoverDataAreFound PROPERTIES LABELS unit ENVIRONMENT MPLBACKEND=Agg)

# The C++ side (src/figures): lookup, crackle figures' script runs and crackle fit's plot, on
# stand-in scripts.
crackle_test(test_figures LABEL unit SOURCES test_figures.cpp LIBS crackle_figures crackle_scene)
target_link_libraries(test_figures PRIVATE crackle_warnings)
