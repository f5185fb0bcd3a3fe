# The scene-parser fuzzer (issue 18). Its inputs run through the target's checks in every build
# (gcc, no libFuzzer); the 10-minute libFuzzer run, label fuzz, builds it with clang on its own.
crackle_test(test_fuzz_regressions LABEL unit SOURCES test_regressions.cpp fuzz_scene.cpp LIBS crackle_scene)
add_test(NAME Fuzz.SceneParserTenMinutes
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${CMAKE_CURRENT_BINARY_DIR}/work)
set_tests_properties(Fuzz.SceneParserTenMinutes PROPERTIES LABELS fuzz SKIP_RETURN_CODE 77 TIMEOUT 1200)
