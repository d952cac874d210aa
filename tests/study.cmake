# Design studies (issue 6): the benchmark and the examples, run as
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
foreach(which c c-pkgconfig python shell synth)
  add_test(NAME example_${which}
    COMMAND bash ${CMAKE_SOURCE_DIR}/examples/check_examples.sh ${which})
  set_tests_properties(example_${which} PROPERTIES FIXTURES_REQUIRED staged
    ENVIRONMENT "${SW_EXAMPLE_ENV}")
endforeach()
# Issue 17: the C example built against the staged install with pkg-config's
# flags (their rpath), as sanitized as the library it links.
if(SIDEWIND_SANITIZE)
  set_property(TEST example_c-pkgconfig APPEND PROPERTY ENVIRONMENT
    "EXAMPLE_CFLAGS=-fsanitize=address,undefined")
endif()

# Issue 17: the Python package (python/), pip-installed offline into a venv
# of the build tree (python_install), then its pytest suite (tests/python)
# and the Python example with that venv's interpreter.
set(SW_PY_VENV ${CMAKE_BINARY_DIR}/python-venv)
set(SW_PY_ENV "SW=${SW_STAGE}/bin/sidewind" "SW_STAGE=${SW_STAGE}" "SW_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_test(NAME python_install COMMAND bash ${CMAKE_SOURCE_DIR}/tests/python/run.sh setup ${SW_PY_VENV})
set_tests_properties(python_install PROPERTIES FIXTURES_REQUIRED staged FIXTURES_SETUP python_venv
  ENVIRONMENT "${SW_PY_ENV}")
add_test(NAME python_pytest COMMAND bash ${CMAKE_SOURCE_DIR}/tests/python/run.sh test ${SW_PY_VENV})
set_tests_properties(python_pytest PROPERTIES FIXTURES_REQUIRED "staged;python_venv" ENVIRONMENT "${SW_PY_ENV}")
set_tests_properties(example_python PROPERTIES FIXTURES_REQUIRED "staged;python_venv")
set_property(TEST example_python APPEND PROPERTY ENVIRONMENT "SW_PYTHON=${SW_PY_VENV}/bin/python")

# Under the sanitizers (issue 8) python3 is not built with ASan: preload its
# runtime for the ctypes example (leak checks off: they would be python's).
if(SIDEWIND_SANITIZE AND SW_ASAN_PRELOAD)
  set_property(TEST example_python APPEND PROPERTY ENVIRONMENT
    "LD_PRELOAD=${SW_ASAN_PRELOAD}" "ASAN_OPTIONS=detect_leaks=0")
  # run.sh preloads it for pytest alone (not for pip or the venv)
  set_property(TEST python_pytest APPEND PROPERTY ENVIRONMENT "SW_ASAN_PRELOAD=${SW_ASAN_PRELOAD}")
endif()
