/* fitshare.c: a band shared among devices, chunk by chunk (fitshare.h). */
#include "fitshare.h"
#include "msg.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    /* the band, shared */
    const sv_fit_config *cfg;
    const sv_geometry *g;
    int npix, nch, chunk;
    sv_band_at at;
    const float *samples;
    const uint8_t *mask;
    float *params;
    uint32_t *flags;
    pthread_mutex_t lock;
    int next;                 /* first pixel of the next chunk to hand out */
} band_share;

typedef struct {
    band_share *b;
    sv_fit_device *d;
    sv_share_stats *stats;
    int rc;
    char err[1024];
} worker;

/* The next chunk's first pixel, or -1 when the band is handed out. */
static int take(band_share *b)
{
    int p0;
    pthread_mutex_lock(&b->lock);
    p0 = b->next < b->npix ? b->next : -1;
    if (p0 >= 0)
        b->next += b->chunk;
    pthread_mutex_unlock(&b->lock);
    return p0;
}

static void stop_all(band_share *b)
{
    pthread_mutex_lock(&b->lock);
    b->next = b->npix;
    pthread_mutex_unlock(&b->lock);
}

static void *run_worker(void *arg)
{
    worker *wk = arg;
    band_share *b = wk->b;
    sv_tile_scratch t;
    int p0;
    wk->rc = -1;
    if (sv_tile_scratch_alloc(&t, b->g, b->nch, b->chunk))
        goto done;
    /* chunks are disjoint, so their results go back without a lock */
    while ((p0 = take(b)) >= 0) {
        int n = b->npix - p0 < b->chunk ? b->npix - p0 : b->chunk;
        if (sv_fitdev_chunk(wk->d, b->cfg, b->g, b->nch, b->npix, b->at, p0, n, b->samples, b->mask, b->params,
                            b->flags, &t, wk->stats->t_stage))
            goto done;
        wk->stats->pixels += n;
    }
    wk->rc = 0;
done:
    if (wk->rc) {
        /* messages are per thread: keep this one for the caller */
        snprintf(wk->err, sizeof wk->err, "device '%s': %s", wk->d->cl->info.name, sv_error_message());
        stop_all(b);
    }
    sv_tile_scratch_free(&t);
    return NULL;
}

int sv_fit_band_shared(sv_fit_device *devs, int ndev, const sv_fit_config *cfg, const sv_geometry *g,
                       int npix, int nch, sv_band_at at, const float *samples, const uint8_t *mask,
                       float *params, uint32_t *flags, int chunk, sv_share_stats *stats)
{
    band_share b = {cfg, g, npix, nch, chunk, at, samples, mask, params, flags, PTHREAD_MUTEX_INITIALIZER, 0};
    worker wk[SV_MAX_DEVICES];
    pthread_t th[SV_MAX_DEVICES];
    int started = 0, rc = 0;
    for (int k = 0; k < ndev; k++) {
        wk[k].b = &b;
        wk[k].d = &devs[k];
        wk[k].stats = &stats[k];
        wk[k].rc = 0;
        wk[k].err[0] = '\0';
        /* device 0 runs on this thread, the others on their own */
        if (k > 0) {
            if (pthread_create(&th[k], NULL, run_worker, &wk[k]) != 0) {
                stop_all(&b);
                rc = sv_error("cannot start the thread of device '%s'", devs[k].cl->info.name);
                break;
            }
            started = k;
        }
    }
    if (rc == 0)
        run_worker(&wk[0]);
    else
        stop_all(&b);
    for (int k = 1; k <= started; k++)
        pthread_join(th[k], NULL);
    pthread_mutex_destroy(&b.lock);
    for (int k = 0; k < ndev && rc == 0; k++)
        if (wk[k].rc)
            rc = sv_error("%s", wk[k].err);
    return rc;
}
