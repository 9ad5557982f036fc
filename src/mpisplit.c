/* mpisplit.c: the MPI calls of a split fit (mpisplit.h). */
#include "mpisplit.h"
#include "msg.h"

#include <stdlib.h>

#ifdef HAVE_MPI
#include <mpi.h>
#endif

sv_mpi sv_mpi_world = {0, 1};

#ifdef HAVE_MPI
static int initialised;

int sv_mpi_init(int *argc, char ***argv, sv_mpi *m)
{
    /* only under mpirun (Open MPI sets OMPI_COMM_WORLD_SIZE): a plain run
     * stays a plain process, with no MPI start-up cost */
    if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMI_SIZE")) {
        *m = sv_mpi_world;
        return 0;
    }
    if (MPI_Init(argc, argv) != MPI_SUCCESS)
        return sv_error("MPI_Init failed");
    initialised = 1;
    MPI_Comm_rank(MPI_COMM_WORLD, &sv_mpi_world.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &sv_mpi_world.size);
    *m = sv_mpi_world;
    return 0;
}

void sv_mpi_finalize(void)
{
    if (initialised)
        MPI_Finalize();
    initialised = 0;
}

void sv_mpi_abort(int code)
{
    if (initialised && sv_mpi_world.size > 1)
        MPI_Abort(MPI_COMM_WORLD, code);
}

int sv_mpi_min_int(int *v)
{
    int in = *v;
    if (MPI_Allreduce(&in, v, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD) != MPI_SUCCESS)
        return sv_error("MPI: cannot agree on the band height");
    return 0;
}

int sv_mpi_send_band(int band, const float *params, size_t nparams, const uint32_t *flags, size_t npix)
{
    if (MPI_Send(params, (int)nparams, MPI_FLOAT, 0, 2 * band, MPI_COMM_WORLD) != MPI_SUCCESS ||
        MPI_Send(flags, (int)npix, MPI_UINT32_T, 0, 2 * band + 1, MPI_COMM_WORLD) != MPI_SUCCESS)
        return sv_error("MPI: cannot send band %d to rank 0", band);
    return 0;
}

int sv_mpi_recv_band(int band, int from, float *params, size_t nparams, uint32_t *flags, size_t npix)
{
    if (MPI_Recv(params, (int)nparams, MPI_FLOAT, from, 2 * band, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
            MPI_SUCCESS ||
        MPI_Recv(flags, (int)npix, MPI_UINT32_T, from, 2 * band + 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE) !=
            MPI_SUCCESS)
        return sv_error("MPI: cannot receive band %d from rank %d", band, from);
    return 0;
}
#else
int sv_mpi_init(int *argc, char ***argv, sv_mpi *m)
{
    (void)argc;
    (void)argv;
    *m = sv_mpi_world;
    return 0;
}

void sv_mpi_finalize(void) {}

void sv_mpi_abort(int code) { (void)code; }

int sv_mpi_min_int(int *v)
{
    (void)v;
    return 0;
}

int sv_mpi_send_band(int band, const float *params, size_t nparams, const uint32_t *flags, size_t npix)
{
    (void)params; (void)nparams; (void)flags; (void)npix;
    return sv_error("band %d: built without MPI", band);
}

int sv_mpi_recv_band(int band, int from, float *params, size_t nparams, uint32_t *flags, size_t npix)
{
    (void)from; (void)params; (void)nparams; (void)flags; (void)npix;
    return sv_error("band %d: built without MPI", band);
}
#endif
