# The figure scripts' own checks (src/figures/common.py).
add_test(NAME Figures.LegendsAndInsetsThatCoverDataAreFound
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_covered.py ${PROJECT_SOURCE_DIR}/src/figures)
set_tests_properties(Figures.LegendsAndInsetsThatCoverDataAreFound PROPERTIES LABELS unit ENVIRONMENT MPLBACKEND=Agg)
