/* clock.h: seconds on the monotonic clock, for the timings a run reports. */
#ifndef SV_CLOCK_H
#define SV_CLOCK_H

#include <time.h>

static inline double sv_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

#endif
