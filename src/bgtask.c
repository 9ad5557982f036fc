/* bgtask.c: a job on a thread of its own (bgtask.h). */
#include "bgtask.h"
#include "clock.h"
#include "msg.h"

#include <stdio.h>
#include <string.h>

static void *run(void *arg)
{
    sv_bgtask *t = arg;
    double t0 = sv_now();
    t->rc = t->job(t->arg);
    if (t->rc)
        snprintf(t->error, sizeof t->error, "%s", sv_error_message());
    t->seconds = sv_now() - t0;
    return NULL;
}

int sv_bgtask_start(sv_bgtask *t, int (*job)(void *), void *arg, const char *what)
{
    int err;
    if (t->running)
        return sv_error("internal: the %s thread is already busy", what);
    t->job = job;
    t->arg = arg;
    t->rc = 0;
    t->error[0] = '\0';
    if ((err = pthread_create(&t->thread, NULL, run, t)) != 0)
        return sv_error("cannot start the %s thread: %s", what, strerror(err));
    t->running = 1;
    return 0;
}

int sv_bgtask_wait(sv_bgtask *t)
{
    if (!t->running)
        return 0;
    pthread_join(t->thread, NULL);
    t->running = 0;
    return t->rc ? sv_error("%s", t->error) : 0;
}
