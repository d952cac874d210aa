# Fuzz harnesses (issue 8, docs/hardening.md).
#
# Every harness fuzz_<name>.c defines LLVMFuzzerTestOneInput.  It is built
# twice:
#   fuzz_<name>_regress  always (gcc or clang): the harness + regress.c, a
#                        main() that replays files; ctest replays the seed
#                        corpus corpus/<name>/ and every input a fuzzer once
#                        failed on, crashes/<name>/, so each finding stays a
#                        regression test in the normal build.
#   fuzz_<name>          with -DSIDEWIND_FUZZ=ON (clang): the libFuzzer
#                        program (tests/fuzz/run.sh runs them).
set(SW_FUZZ_HARNESSES design terrain study stl cli)
if(EXISTS ${CMAKE_SOURCE_DIR}/include/sidewind/study.h)
  list(APPEND SW_FUZZ_HARNESSES studydb) # the study database reader (issue 6)
endif()
if(EXISTS ${CMAKE_SOURCE_DIR}/include/sidewind/experiments.h)
  list(APPEND SW_FUZZ_HARNESSES experiments) # the experiments-file reader (issue 14)
endif()
set(SW_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# fuzz_cli runs the real command line: the CLI sources with main() renamed,
# linked like the sidewind program (whatever other modules added to it).
get_target_property(SW_FUZZ_CLI_SOURCES sidewind_cli SOURCES)
get_target_property(SW_FUZZ_CLI_LIBS sidewind_cli LINK_LIBRARIES)
get_target_property(SW_FUZZ_CLI_INCS sidewind_cli INCLUDE_DIRECTORIES)
get_target_property(SW_FUZZ_CLI_DEFS sidewind_cli COMPILE_DEFINITIONS)
add_library(sw_fuzz_cli_objs OBJECT ${SW_FUZZ_CLI_SOURCES})
target_compile_definitions(sw_fuzz_cli_objs PRIVATE main=sw_cli_main)
if(SW_FUZZ_CLI_DEFS)
  target_compile_definitions(sw_fuzz_cli_objs PRIVATE ${SW_FUZZ_CLI_DEFS})
endif()
if(SW_FUZZ_CLI_INCS)
  target_include_directories(sw_fuzz_cli_objs PRIVATE ${SW_FUZZ_CLI_INCS})
endif()
target_link_libraries(sw_fuzz_cli_objs PRIVATE ${SW_FUZZ_CLI_LIBS})
target_compile_options(sw_fuzz_cli_objs PRIVATE -w) # warnings are the CLI target's business

function(sw_fuzz_target target name)
  target_sources(${target} PRIVATE ${SW_FUZZ_DIR}/fuzz_${name}.c)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wshadow -Wpedantic)
  target_compile_definitions(${target} PRIVATE SW_FUZZ_BASE_DIR="${CMAKE_SOURCE_DIR}/designs")
  target_link_libraries(${target} PRIVATE sidewind m) # m: fuzz_experiments checks sd/sqrt(trials)
  if(name STREQUAL "cli")
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:sw_fuzz_cli_objs>)
    target_link_libraries(${target} PRIVATE ${SW_FUZZ_CLI_LIBS})
  endif()
endfunction()

foreach(h ${SW_FUZZ_HARNESSES})
  add_executable(fuzz_${h}_regress ${SW_FUZZ_DIR}/regress.c)
  sw_fuzz_target(fuzz_${h}_regress ${h})
  set(dirs ${SW_FUZZ_DIR}/corpus/${h})
  if(EXISTS ${SW_FUZZ_DIR}/crashes/${h})
    list(APPEND dirs ${SW_FUZZ_DIR}/crashes/${h})
  endif()
  add_test(NAME fuzz_${h}_regress COMMAND fuzz_${h}_regress ${dirs})
  # the regressions must not leave files behind, so they run in a scratch folder
  set_tests_properties(fuzz_${h}_regress PROPERTIES WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  if(SIDEWIND_SANITIZE)
    # Third-party leaks that some saved inputs reach (libfyaml, assimp) are
    # suppressed by function name in tests/lsan.supp, which needs the full
    # stack of each allocation: the fast unwinder stops at the first library
    # built without frame pointers.
    set_tests_properties(fuzz_${h}_regress PROPERTIES ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0;LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0")
  endif()
  if(SIDEWIND_FUZZ)
    add_executable(fuzz_${h})
    sw_fuzz_target(fuzz_${h} ${h})
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
