/* bgtask.h: one job at a time on a thread of its own, with its failure
 * message kept (messages are per thread) and its time measured: the band
 * reader (prefetch.h) and the band writer (postwrite.h). */
#ifndef SV_BGTASK_H
#define SV_BGTASK_H

#include <pthread.h>

typedef struct {
    int (*job)(void *arg);   /* 0, or -1 with a message */
    void *arg;
    pthread_t thread;
    int running, rc;
    double seconds;          /* the last job's own time */
    char error[2048];        /* its message */
} sv_bgtask;

/* Starts job(arg); `what` names the thread in the error when it cannot start. */
int sv_bgtask_start(sv_bgtask *t, int (*job)(void *), void *arg, const char *what);
/* Waits for the job in flight, if any; 0, or -1 with the job's message. */
int sv_bgtask_wait(sv_bgtask *t);

#endif
