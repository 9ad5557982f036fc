/* mpisplit.h: several processes, one fit (docs/fit.md, "Several machines").
 * Under `mpirun -np K`, band b of a fit belongs to rank b mod K; every rank
 * streams the capture (the readers only go forward), fits its own bands and
 * sends their results to rank 0, which receives them in band order and
 * alone writes the outputs.  Without MPI (or outside mpirun) there is one
 * rank and these calls are never needed. */
#ifndef SV_MPISPLIT_H
#define SV_MPISPLIT_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    int rank, size;
} sv_mpi;

/* MPI_Init when built with MPI; rank 0 of 1 otherwise. */
int sv_mpi_init(int *argc, char ***argv, sv_mpi *m);
void sv_mpi_finalize(void);
/* A failed rank ends the whole job (the others would wait for it forever). */
void sv_mpi_abort(int code);
/* The smallest *v over the ranks, into *v. */
int sv_mpi_min_int(int *v);
/* One band's results, to rank 0 / from rank `from`. */
int sv_mpi_send_band(int band, const float *params, size_t nparams, const uint32_t *flags, size_t npix);
int sv_mpi_recv_band(int band, int from, float *params, size_t nparams, uint32_t *flags, size_t npix);

extern sv_mpi sv_mpi_world;

#endif
