/* prefetch.c: the band reader thread. */
#include "prefetch.h"

static int read_band(void *arg)
{
    sv_prefetch *pf = arg;
    return sv_capture_read_band(pf->cap, pf->rows, pf->samples, pf->mask);
}

int sv_prefetch_start(sv_prefetch *pf, sv_capture *cap, int rows, float *samples, uint8_t *mask)
{
    pf->cap = cap;
    pf->rows = rows;
    pf->samples = samples;
    pf->mask = mask;
    return sv_bgtask_start(&pf->task, read_band, pf, "reader");
}

int sv_prefetch_wait(sv_prefetch *pf)
{
    return sv_bgtask_wait(&pf->task);
}
