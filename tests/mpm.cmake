# issue 7: MPM solver and terrain calibration (tests/test_mpm*.c and
# tests/cli_calibrate*.sh are picked up by the globs in tests/CMakeLists.txt).
add_executable(bench_mpm ${CMAKE_CURRENT_SOURCE_DIR}/bench_mpm.c)
target_compile_options(bench_mpm PRIVATE -O3 -fno-math-errno $<$<BOOL:${SIDEWIND_NATIVE}>:-march=native>)
sw_library_for(${CMAKE_CURRENT_SOURCE_DIR}/bench_mpm.c lib)
target_link_libraries(bench_mpm PRIVATE ${lib} OpenMP::OpenMP_C m)
add_test(NAME bench_mpm_smoke COMMAND bench_mpm --quick)
