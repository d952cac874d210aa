# Design studies (issue 6): the benchmark and the three examples, run as
# tests (tests/cli_study*.sh and tests/test_study*.c are globbed already).

# Benchmark: a 1000-case study with 1 and 2 threads (README, Performance).
add_executable(bench_study bench_study.c)
target_link_libraries(bench_study PRIVATE sidewind m)
add_test(NAME bench_study_smoke COMMAND bench_study --quick)

# Example (a): a C program built against the library.
add_executable(example_study_api ${CMAKE_SOURCE_DIR}/examples/study_api.c)
target_compile_options(example_study_api PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(example_study_api PRIVATE sidewind)
# Issue 14: the generator of designs/experiments-synthetic.csv, a C program
# on the public API too (its test is check_examples.sh synth).
add_executable(example_experiments_synth ${CMAKE_SOURCE_DIR}/examples/experiments_synth.c)
target_compile_options(example_experiments_synth PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(example_experiments_synth PRIVATE sidewind m)

# Each example runs and one of its numbers is checked against sidewind eval.
set(SW_EXAMPLE_ENV
  "SW=${SW_STAGE}/bin/sidewind"
  "SW_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "EXAMPLE_C=$<TARGET_FILE:example_study_api>"
  "EXAMPLE_SYNTH=$<TARGET_FILE:example_experiments_synth>"
  "SIDEWIND_LIB=$<TARGET_FILE:sidewind>")
foreach(which c python shell synth)
  add_test(NAME example_${which}
    COMMAND bash ${CMAKE_SOURCE_DIR}/examples/check_examples.sh ${which})
  set_tests_properties(example_${which} PROPERTIES FIXTURES_REQUIRED staged
    ENVIRONMENT "${SW_EXAMPLE_ENV}")
endforeach()

# Under the sanitizers (issue 8) python3 is not built with ASan: preload its
# runtime for the ctypes example (leak checks off: they would be python's).
if(SIDEWIND_SANITIZE AND SW_ASAN_PRELOAD)
  set_property(TEST example_python APPEND PROPERTY ENVIRONMENT
    "LD_PRELOAD=${SW_ASAN_PRELOAD}" "ASAN_OPTIONS=detect_leaks=0")
endif()
