# Hardening builds (issue 8, docs/hardening.md).  Included from the top-level
# CMakeLists.txt before any target, so add_compile_options/add_link_options
# reach every target: the library, the CLI, the tests, the CGAL objects.
#
#   SIDEWIND_SANITIZE  AddressSanitizer + UndefinedBehaviorSanitizer (gcc or
#                      clang).  Every UB report aborts (-fno-sanitize-recover):
#                      a finding fails the test that met it instead of
#                      scrolling past in its log.
#   SIDEWIND_FUZZ      libFuzzer harnesses in tests/fuzz (clang only): the C
#                      sources get coverage instrumentation on top of ASan and
#                      UBSan; the harness executables link -fsanitize=fuzzer.
option(SIDEWIND_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SIDEWIND_FUZZ "Build the libFuzzer harnesses of tests/fuzz (needs clang; implies SIDEWIND_SANITIZE)" OFF)

if(SIDEWIND_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SIDEWIND_FUZZ needs clang: configure with CC=clang CXX=clang++")
  endif()
  set(SIDEWIND_SANITIZE ON CACHE BOOL "" FORCE)
  # coverage feedback only where the parsers are (our C code), not in CGAL
  add_compile_options($<$<COMPILE_LANGUAGE:C>:-fsanitize=fuzzer-no-link>)
endif()

if(SIDEWIND_SANITIZE)
  # -g: reports name file:line.  Release keeps -O3: the suite must fit CI.
  # Our code is C: it is instrumented.  The C++ is CGAL's header code behind
  # src/parts/cgal/*.cpp; instrumented, test_parts took 12 minutes instead of
  # seconds, more than half the CI budget, for a third-party library with
  # its own test suite.  It runs uninstrumented (its allocations still go
  # through ASan's malloc, so our misuse of its memory is still caught).
  add_compile_options($<$<COMPILE_LANGUAGE:C>:-fsanitize=address,undefined>
                      $<$<COMPILE_LANGUAGE:C>:-fno-sanitize-recover=all>
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  # The runtime a program that is not built with ASan (python3 loading
  # libsidewind.so through ctypes) must preload; tests use it as
  #   LD_PRELOAD=${SW_ASAN_PRELOAD}
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE SW_ASAN_PRELOAD OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(CMAKE_C_COMPILER_ID MATCHES "Clang")
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libclang_rt.asan-x86_64.so
                    OUTPUT_VARIABLE SW_ASAN_PRELOAD OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
endif()
