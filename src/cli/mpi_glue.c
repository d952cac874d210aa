/* The MPI plugin of `sidewind study` (src/cli/mpi_glue.h): the only file
 * compiled against <mpi.h> and linked to MPI, built as a loadable module
 * (cmake/study.cmake) that the program dlopens only under mpirun.  A file
 * and a module of its own so that the program's NEEDED list has no MPI
 * and every other command starts without mapping it; the interface is
 * plain C, so no MPI implementation's internal names leak into the
 * program. */
#include "cli/mpi_glue.h"

#include <mpi.h>

int sw_mpi_glue_init(void)
{
    return MPI_Init(NULL, NULL);
}

int sw_mpi_glue_rank_size(int *rank, int *size)
{
    int e = MPI_Comm_rank(MPI_COMM_WORLD, rank);
    return e ? e : MPI_Comm_size(MPI_COMM_WORLD, size);
}

int sw_mpi_glue_max_int(int v, int *out)
{
    return MPI_Allreduce(&v, out, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
}

int sw_mpi_glue_finalize(void)
{
    return MPI_Finalize();
}
