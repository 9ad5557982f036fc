/* prefetch.c: the band reader thread. */
#include "prefetch.h"
#include "clock.h"
#include "msg.h"

#include <stdio.h>
#include <string.h>

static void *reader(void *arg)
{
    sv_prefetch *pf = arg;
    double t = sv_now();
    pf->rc = sv_capture_read_band(pf->cap, pf->rows, pf->samples, pf->mask);
    if (pf->rc)
        snprintf(pf->error, sizeof pf->error, "%s", sv_error_message());
    pf->seconds = sv_now() - t;
    return NULL;
}

int sv_prefetch_start(sv_prefetch *pf, sv_capture *cap, int rows, float *samples, uint8_t *mask)
{
    int err;
    if (pf->running)
        return sv_error("internal: a band is already being read");
    pf->cap = cap;
    pf->rows = rows;
    pf->samples = samples;
    pf->mask = mask;
    pf->rc = 0;
    pf->error[0] = '\0';
    if ((err = pthread_create(&pf->thread, NULL, reader, pf)) != 0)
        return sv_error("cannot start the reader thread: %s", strerror(err));
    pf->running = 1;
    return 0;
}

int sv_prefetch_wait(sv_prefetch *pf)
{
    if (!pf->running)
        return 0;
    pthread_join(pf->thread, NULL);
    pf->running = 0;
    return pf->rc ? sv_error("%s", pf->error) : 0;
}
