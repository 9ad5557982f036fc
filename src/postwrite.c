/* postwrite.c: the band writer thread. */
#include "postwrite.h"

static int write_band(void *arg)
{
    sv_postwrite *pw = arg;
    return sv_maps_write_band(pw->maps, pw->rows, pw->params, pw->flags);
}

int sv_postwrite_start(sv_postwrite *pw, sv_maps *maps, int rows, const float *params,
                       const uint32_t *flags)
{
    pw->maps = maps;
    pw->rows = rows;
    pw->params = params;
    pw->flags = flags;
    return sv_bgtask_start(&pw->task, write_band, pw, "writer");
}

int sv_postwrite_wait(sv_postwrite *pw)
{
    return sv_bgtask_wait(&pw->task);
}
