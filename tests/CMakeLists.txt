pkg_check_modules(CMOCKA REQUIRED IMPORTED_TARGET cmocka)

# Unit tests: every tests/test_*.c is one cmocka program and one ctest.
file(GLOB SW_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
# A test that includes an internal header (src/<subsystem>/...) checks
# internal functions: it links sidewind_internal, the static library of the
# same objects; the others link the shared library, its public API only.
function(sw_library_for src out)
  file(STRINGS ${src} internal REGEX "^#include \"(base|model|optimize|parts|report|study|mpm)/")
  if(internal)
    set(${out} sidewind_internal PARENT_SCOPE)
  else()
    set(${out} sidewind PARENT_SCOPE)
  endif()
endfunction()
foreach(src ${SW_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  sw_library_for(${src} lib)
  target_link_libraries(${name} PRIVATE ${lib} PkgConfig::CMOCKA m)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "SW_SOURCE_DIR=${CMAKE_SOURCE_DIR};SW_REFERENCE_DIR=${CMAKE_SOURCE_DIR}/../shared/reference")
endforeach()
# test_volume meshes the 4 parts of 200 random designs with CGAL (like
# test_margins, a parts test): the sanitizer build checks 8 of them (it
# looks for memory errors on the same code paths; 40 took 440 s of the CI's
# 90 minutes, 11 s per design under ASan against 0.8 s in the release build;
# 16 took 107 s of the 35 minutes the whole test job is to fit in).
# test_parts builds 8 random designs, the sanitizer build 4 (86 s for 8).
if(SIDEWIND_SANITIZE)
  set_property(TEST test_volume APPEND PROPERTY ENVIRONMENT "SW_VOLUME_RANDOM=8")
  set_property(TEST test_parts APPEND PROPERTY ENVIRONMENT "SW_PARTS_RANDOM=4")
endif()

# Benchmarks: built here, run by hand (see README, Performance).
add_executable(bench bench.c)
target_compile_options(bench PRIVATE -O3 -fno-math-errno $<$<BOOL:${SIDEWIND_NATIVE}>:-march=native>)
sw_library_for(${CMAKE_CURRENT_SOURCE_DIR}/bench.c lib)
target_link_libraries(bench PRIVATE ${lib} m)
add_test(NAME bench_smoke COMMAND bench --quick)
add_executable(convergence convergence.c)
target_link_libraries(convergence PRIVATE sidewind m)
add_executable(bench_optimize bench_optimize.c)
target_link_libraries(bench_optimize PRIVATE sidewind m)
add_test(NAME bench_optimize_smoke COMMAND bench_optimize --quick)
set_tests_properties(bench_optimize_smoke PROPERTIES ENVIRONMENT "SW_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_executable(bench_fit bench_fit.c)
target_link_libraries(bench_fit PRIVATE sidewind m)
add_test(NAME bench_fit_smoke COMMAND bench_fit --quick)
set_tests_properties(bench_fit_smoke PROPERTIES ENVIRONMENT "SW_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
add_executable(bench_export bench_export.c)
target_link_libraries(bench_export PRIVATE sidewind m)
add_test(NAME bench_export_smoke COMMAND bench_export --quick)
add_executable(bench_force bench_force.c)
target_compile_options(bench_force PRIVATE -O3 -fno-math-errno)
sw_library_for(${CMAKE_CURRENT_SOURCE_DIR}/bench_force.c lib)
target_link_libraries(bench_force PRIVATE ${lib} m)
add_test(NAME bench_force_smoke COMMAND bench_force --quick)
add_executable(bench_mass bench_mass.c)
target_link_libraries(bench_mass PRIVATE sidewind m)
add_test(NAME bench_mass_smoke COMMAND bench_mass --quick)

# The library's own steady state, for the CLI tests to compare eval and
# sweep with (SW_STEADY_CHECK).
add_executable(steady_check steady_check.c)
target_compile_options(steady_check PRIVATE -Wall -Wextra)
target_link_libraries(steady_check PRIVATE sidewind m)

# CLI end-to-end tests run the installed binary: install into a staging
# prefix first, then run every tests/cli_*.sh against it.
set(SW_STAGE ${CMAKE_BINARY_DIR}/stage)
add_test(NAME install_stage
  COMMAND ${CMAKE_COMMAND} --install ${CMAKE_BINARY_DIR} --prefix ${SW_STAGE})
set_tests_properties(install_stage PROPERTIES FIXTURES_SETUP staged)
file(GLOB SW_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.sh)
foreach(script ${SW_CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${script})
  set_tests_properties(${name} PROPERTIES FIXTURES_REQUIRED staged
    ENVIRONMENT "SW=${SW_STAGE}/bin/sidewind;SW_SOURCE_DIR=${CMAKE_SOURCE_DIR};SW_REFERENCE_DIR=${CMAKE_SOURCE_DIR}/../shared/reference;SW_STEADY_CHECK=$<TARGET_FILE:steady_check>")
endforeach()
# The longest tests start first (a clean clone has no timings of ctest's
# own, and a long test started last decides when a stage ends): their
# costs, about, in seconds in the sanitizer build (issue 19).
set_tests_properties(cli_export test_volume cli_report test_parts PROPERTIES COST 250)
set_tests_properties(cli_study cli_holes cli_calibrate cli_exit cli_interrupt test_fit PROPERTIES COST 100)
# assimp, Ipopt and PLplot: not linked, loaded by the commands that need them (issue 18)
add_test(NAME lazy_load COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lazy_load.sh $<TARGET_FILE:sidewind>)
set_tests_properties(lazy_load PROPERTIES FIXTURES_REQUIRED staged
  ENVIRONMENT "SW=${SW_STAGE}/bin/sidewind;SW_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
# The generated docs agree with the installed binary (scripts/docs.py --check).
add_test(NAME docs_sync COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_sync.sh)
set_tests_properties(docs_sync PROPERTIES FIXTURES_REQUIRED staged
  ENVIRONMENT "SW=${SW_STAGE}/bin/sidewind;SW_SOURCE_DIR=${CMAKE_SOURCE_DIR}")

# Per-capability test blocks, each owned by its module.
include(${CMAKE_CURRENT_SOURCE_DIR}/study.cmake OPTIONAL)    # issue 6: studies, examples
include(${CMAKE_CURRENT_SOURCE_DIR}/mpm.cmake OPTIONAL)      # issue 7: MPM, calibration
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)   # issue 8: fuzz regressions
  add_subdirectory(fuzz)
endif()

# The public headers compile as C++ (-pedantic -Werror, with every _INIT
# macro) and a C++ program calls the library (issue 13, header hygiene).
add_executable(headers_cxx headers_cxx.cpp)
set_target_properties(headers_cxx PROPERTIES CXX_STANDARD 20 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(headers_cxx PRIVATE -Wall -Wextra -Werror -pedantic)
target_link_libraries(headers_cxx PRIVATE sidewind)
add_test(NAME headers_cxx COMMAND headers_cxx)

# The shared library exports exactly the functions and data the public
# headers declare (visibility: src/sidewind.map).
add_test(NAME exported_symbols
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exported_symbols.sh $<TARGET_FILE:sidewind> ${CMAKE_SOURCE_DIR}/include)

# The subsystems depend on each other one way (docs/architecture.md): every
# include under src/ points down or within its folder.
add_test(NAME layering COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layering.sh ${CMAKE_SOURCE_DIR}/src)
add_test(NAME lib_messages COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lib_messages.sh ${CMAKE_SOURCE_DIR}/src)
