cmake_minimum_required(VERSION 3.25)
project(sidewind VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(SIDEWIND_NATIVE "Optimise for this machine's CPU (-march=native)" ON)
option(SIDEWIND_TESTS "Build the tests and benchmarks" ON)

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FYAML REQUIRED IMPORTED_TARGET libfyaml)
find_package(assimp 5.2 CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(NLopt CONFIG REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# plots of the HTML report: PLplot's CMake config is broken (missing tclmatrix), use pkg-config
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
find_package(ZLIB REQUIRED)
find_package(CGAL CONFIG REQUIRED)

# IEEE-exact maths (no -ffast-math); -fno-math-errno lets sqrt vectorise.
set(SW_OPT_FLAGS -O3 -fno-math-errno)
if(SIDEWIND_NATIVE)
  list(APPEND SW_OPT_FLAGS -march=native)
endif()
set(SW_WARN_FLAGS -Wall -Wextra -Wshadow -Wpedantic -Wno-unused-parameter -Werror=implicit-function-declaration)
# sanitizer / fuzzing build options (issue 8); must come before the targets
include(${CMAKE_SOURCE_DIR}/cmake/hardening.cmake OPTIONAL)

# The library: one folder per subsystem under src/ (docs/architecture.md),
# everything but the command line (src/cli/).  Internal headers are named by
# their path from src/ ("model/anchor.h").  The sources compile once, into
# sidewind_objs, which makes two libraries:
#   sidewind           the shared library users link: it exports the public
#                      API only, the sw_ names of include/sidewind/ (the
#                      version script src/sidewind.map; tests/exported_symbols.sh
#                      compares the two lists);
#   sidewind_internal  a static library of the same objects, for the tests
#                      and benchmarks that check internal functions (sw__...).
# Link dependencies go on sidewind_objs (PUBLIC), so both libraries get them.
file(GLOB_RECURSE SW_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.c)
list(FILTER SW_LIB_SOURCES EXCLUDE REGEX "/src/cli/")
add_library(sidewind_objs OBJECT ${SW_LIB_SOURCES})
set_target_properties(sidewind_objs PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(sidewind_objs PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(sidewind_objs PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(sidewind_objs PRIVATE ${SW_WARN_FLAGS} $<$<CONFIG:Release>:${SW_OPT_FLAGS}>)
target_link_libraries(sidewind_objs PUBLIC PkgConfig::FYAML OpenMP::OpenMP_C m)
target_link_libraries(sidewind_objs PUBLIC NLopt::nlopt ZLIB::ZLIB) # ZLIB: PNG renders, 3MF
# assimp (meshes other than binary STL), Ipopt and PLplot (report plots) are
# not linked: loaded on first use by their SONAMEs (cmake/dynlib.cmake)
include(${CMAKE_SOURCE_DIR}/cmake/dynlib.cmake)

add_library(sidewind SHARED)
target_link_libraries(sidewind PRIVATE sidewind_objs)
target_include_directories(sidewind PUBLIC
  $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(sidewind PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
  LINK_DEPENDS ${CMAKE_SOURCE_DIR}/src/sidewind.map)
target_link_options(sidewind PRIVATE -Wl,--version-script=${CMAKE_SOURCE_DIR}/src/sidewind.map)

add_library(sidewind_internal STATIC)
target_link_libraries(sidewind_internal PUBLIC sidewind_objs)
target_include_directories(sidewind_internal PUBLIC ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src)

# CGAL (C++, header-only, ~45 s and 1.7 GiB per translation unit): all of it
# in src/parts/cgal/*.cpp behind a C header, built as an object library so that its
# compile options (C++ only) stay away from the C sources.
file(GLOB SW_CGAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/parts/cgal/*.cpp)
if(SW_CGAL_SOURCES)
  add_library(sidewind_cgal OBJECT ${SW_CGAL_SOURCES})
  set_target_properties(sidewind_cgal PROPERTIES POSITION_INDEPENDENT_CODE ON
    CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
  target_include_directories(sidewind_cgal PRIVATE ${CMAKE_SOURCE_DIR}/include ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(sidewind_cgal PRIVATE -O2 -Wall -Wno-unused-parameter)
  target_link_libraries(sidewind_cgal PRIVATE CGAL::CGAL)
  target_sources(sidewind PRIVATE $<TARGET_OBJECTS:sidewind_cgal>)
  target_sources(sidewind_internal PRIVATE $<TARGET_OBJECTS:sidewind_cgal>)
  target_link_libraries(sidewind_objs PUBLIC gmp mpfr Threads::Threads)
endif()

file(GLOB SW_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.c)
list(FILTER SW_CLI_SOURCES EXCLUDE REGEX "/mpi_glue\\.c$") # the MPI module (cmake/study.cmake)
add_executable(sidewind_cli ${SW_CLI_SOURCES})
set_target_properties(sidewind_cli PROPERTIES OUTPUT_NAME sidewind
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_include_directories(sidewind_cli PRIVATE ${CMAKE_SOURCE_DIR}/src)
target_compile_options(sidewind_cli PRIVATE ${SW_WARN_FLAGS} $<$<CONFIG:Release>:${SW_OPT_FLAGS}>)
target_link_libraries(sidewind_cli PRIVATE sidewind OpenMP::OpenMP_C m)
# study database and cluster runs (issue 6): links onto the targets above
include(${CMAKE_SOURCE_DIR}/cmake/study.cmake OPTIONAL)

install(TARGETS sidewind sidewind_cli
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/sidewind DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY designs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sidewind/designs)
# the .pc file finds the prefix relative to itself, so any --prefix works
string(REGEX REPLACE "[^/]+" ".." SW_PC_REL "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
configure_file(sidewind.pc.in ${CMAKE_BINARY_DIR}/sidewind.pc @ONLY)
install(FILES ${CMAKE_BINARY_DIR}/sidewind.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(SIDEWIND_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
