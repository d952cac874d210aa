/* The plain C interface of the MPI plugin (src/cli/mpi_glue.c, built as a
 * module of its own): `sidewind study` loads it only when launched by
 * mpirun, so that the program does not link MPI and plain commands never
 * map it (docs/architecture.md, "Optional libraries").  The names here are
 * what the loader (cmd_study.c) looks up with dlsym; MPI's own types stay
 * inside the module.  Every function returns 0 on success, MPI's error
 * code otherwise; all run on MPI_COMM_WORLD. */
#ifndef SW_CLI_MPI_GLUE_H
#define SW_CLI_MPI_GLUE_H

/* MPI_Init(NULL, NULL). */
int sw_mpi_glue_init(void);
/* This process's rank and the number of ranks. */
int sw_mpi_glue_rank_size(int *rank, int *size);
/* *out = the largest v over the ranks (MPI_Allreduce, MPI_INT, MPI_MAX). */
int sw_mpi_glue_max_int(int v, int *out);
/* MPI_Finalize(). */
int sw_mpi_glue_finalize(void);

#endif
