# assimp, Ipopt and PLplot are loaded on first use (src/base/dynlib.c,
# docs/architecture.md "Optional libraries"), not linked: the library is
# compiled against their headers and told the SONAME to dlopen, read here
# from the file CMake found (so a rebuilt or renamed library is followed).
# Included by CMakeLists.txt after sidewind_objs exists.

# The SONAME of the shared library `file` (objdump -p), into `out`.
function(sw_soname out file)
  get_filename_component(real "${file}" REALPATH)
  execute_process(COMMAND ${CMAKE_OBJDUMP} -p "${real}" OUTPUT_VARIABLE dump RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT dump MATCHES "SONAME[ \t]+([^ \t\r\n]+)")
    message(FATAL_ERROR "cannot read the SONAME of ${file} with ${CMAKE_OBJDUMP} -p")
  endif()
  set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()

# The entry of a pkg-config LINK_LIBRARIES list that is lib<name>.so.
function(sw_pkg_library out list name)
  foreach(f ${list})
    if(f MATCHES "/lib${name}\\.so")
      set(${out} "${f}" PARENT_SCOPE)
      return()
    endif()
  endforeach()
  message(FATAL_ERROR "pkg-config gave no full path to lib${name}.so (got: ${list})")
endfunction()

get_target_property(SW_ASSIMP_FILE assimp::assimp LOCATION)
sw_soname(SW_ASSIMP_SONAME "${SW_ASSIMP_FILE}")
sw_pkg_library(SW_IPOPT_FILE "${IPOPT_LINK_LIBRARIES}" ipopt)
sw_soname(SW_IPOPT_SONAME "${SW_IPOPT_FILE}")
sw_pkg_library(SW_PLPLOT_FILE "${PLPLOT_LINK_LIBRARIES}" plplot)
sw_soname(SW_PLPLOT_SONAME "${SW_PLPLOT_FILE}")
message(STATUS "loaded on first use: ${SW_ASSIMP_SONAME} ${SW_IPOPT_SONAME} ${SW_PLPLOT_SONAME}")

target_compile_definitions(sidewind_objs PRIVATE
  SW_ASSIMP_SONAME="${SW_ASSIMP_SONAME}" SW_IPOPT_SONAME="${SW_IPOPT_SONAME}" SW_PLPLOT_SONAME="${SW_PLPLOT_SONAME}")
# their headers only (and the compile flags pkg-config gives)
target_include_directories(sidewind_objs PRIVATE
  $<TARGET_PROPERTY:assimp::assimp,INTERFACE_INCLUDE_DIRECTORIES> ${IPOPT_INCLUDE_DIRS} ${PLPLOT_INCLUDE_DIRS})
target_compile_options(sidewind_objs PRIVATE ${IPOPT_CFLAGS_OTHER} ${PLPLOT_CFLAGS_OTHER})
target_link_libraries(sidewind_objs PUBLIC ${CMAKE_DL_LIBS})
