/* prefetch.h: reads the capture's next band on a thread of its own while the
 * device fits the current one (decoding PNG rows and the device's work then
 * overlap).  One band in flight at a time; the capture is touched by that
 * thread only until sv_prefetch_wait returns. */
#ifndef SV_PREFETCH_H
#define SV_PREFETCH_H

#include <stdint.h>

#include "bgtask.h"
#include "capture.h"

typedef struct {
    sv_capture *cap;
    int rows;
    float *samples;
    uint8_t *mask;
    sv_bgtask task;          /* task.seconds: the last read's own time */
} sv_prefetch;

/* Starts reading `rows` rows into samples and mask. */
int sv_prefetch_start(sv_prefetch *pf, sv_capture *cap, int rows, float *samples, uint8_t *mask);
/* Waits for the read in flight, if any; 0, or -1 with its message. */
int sv_prefetch_wait(sv_prefetch *pf);

#endif
