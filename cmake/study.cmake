# Design studies (issue 6): the results database (SQLite) in the library,
# cluster runs (MPI) in the command-line tool only, so that the library and
# plain runs never depend on MPI.  Included after the targets exist.
find_package(SQLite3 REQUIRED)
target_link_libraries(sidewind_objs PUBLIC SQLite::SQLite3)

# MPI is optional: without it `sidewind study` runs on one machine and
# shards are run and merged by hand (--shard K/N, sidewind study merge).
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND)
  target_link_libraries(sidewind_cli PRIVATE MPI::MPI_C)
  target_compile_definitions(sidewind_cli PRIVATE SW_HAVE_MPI=1)
endif()
