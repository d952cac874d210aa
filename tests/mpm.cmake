# issue 7: MPM solver and terrain calibration (tests/test_mpm*.c and
# tests/cli_calibrate*.sh are picked up by the globs in tests/CMakeLists.txt).
add_executable(bench_mpm ${CMAKE_CURRENT_SOURCE_DIR}/bench_mpm.c)
target_include_directories(bench_mpm PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(bench_mpm PRIVATE -O3 -fno-math-errno $<$<BOOL:${SIDEWIND_NATIVE}>:-march=native>)
target_link_libraries(bench_mpm PRIVATE sidewind OpenMP::OpenMP_C m)
add_test(NAME bench_mpm_smoke COMMAND bench_mpm --quick)
