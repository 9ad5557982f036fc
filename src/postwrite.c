/* postwrite.c: the band writer thread. */
#include "postwrite.h"
#include "clock.h"
#include "msg.h"

#include <stdio.h>
#include <string.h>

static void *writer(void *arg)
{
    sv_postwrite *pw = arg;
    double t = sv_now();
    pw->rc = sv_maps_write_band(pw->maps, pw->rows, pw->params, pw->flags);
    if (pw->rc)
        snprintf(pw->error, sizeof pw->error, "%s", sv_error_message());
    pw->seconds += sv_now() - t;
    return NULL;
}

int sv_postwrite_start(sv_postwrite *pw, sv_maps *maps, int rows, const float *params,
                       const uint32_t *flags)
{
    int err;
    if (pw->running)
        return sv_error("internal: a band is already being written");
    pw->maps = maps;
    pw->rows = rows;
    pw->params = params;
    pw->flags = flags;
    pw->rc = 0;
    pw->error[0] = '\0';
    if ((err = pthread_create(&pw->thread, NULL, writer, pw)) != 0)
        return sv_error("cannot start the writer thread: %s", strerror(err));
    pw->running = 1;
    return 0;
}

int sv_postwrite_wait(sv_postwrite *pw)
{
    if (!pw->running)
        return 0;
    pthread_join(pw->thread, NULL);
    pw->running = 0;
    return pw->rc ? sv_error("%s", pw->error) : 0;
}
