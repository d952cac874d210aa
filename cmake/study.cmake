# Design studies (issue 6): the results database (SQLite) in the library,
# cluster runs (MPI) in the command-line tool only, so that the library and
# plain runs never depend on MPI.  Included after the targets exist.
find_package(SQLite3 REQUIRED)
target_link_libraries(sidewind_objs PUBLIC SQLite::SQLite3)

# MPI is optional: without it `sidewind study` runs on one machine and
# shards are run and merged by hand (--shard K/N, sidewind study merge).
# With it, the program still does not link MPI (issue 18): the MPI calls
# are in a module, src/cli/mpi_glue.c, that `sidewind study` dlopens only
# under mpirun, from the path SW_MPI_MODULE relative to the program's own
# directory (installed: LIBDIR/sidewind/ beside BINDIR, for any --prefix;
# in the build tree the module lies beside the program).
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  add_library(sidewind_mpi MODULE ${CMAKE_SOURCE_DIR}/src/cli/mpi_glue.c)
  set_target_properties(sidewind_mpi PROPERTIES PREFIX "" OUTPUT_NAME sidewind-mpi
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} INSTALL_RPATH_USE_LINK_PATH ON) # MPI in /opt too
  target_include_directories(sidewind_mpi PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(sidewind_mpi PRIVATE ${SW_WARN_FLAGS})
  target_link_libraries(sidewind_mpi PRIVATE MPI::MPI_C)
  set(SW_MPI_NAME sidewind-mpi${CMAKE_SHARED_MODULE_SUFFIX})
  file(RELATIVE_PATH SW_MPI_REL ${CMAKE_INSTALL_FULL_BINDIR}
    ${CMAKE_INSTALL_FULL_LIBDIR}/sidewind/${SW_MPI_NAME})
  target_compile_definitions(sidewind_cli PRIVATE SW_HAVE_MPI=1
    SW_MPI_MODULE="${SW_MPI_REL}" SW_MPI_MODULE_NAME="${SW_MPI_NAME}")
  target_link_libraries(sidewind_cli PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(sidewind_cli sidewind_mpi)
  install(TARGETS sidewind_mpi LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/sidewind)
endif()
