/* postwrite.h: writes a fitted band into the maps on a thread of its own
 * while the device fits the next band (encoding EXR and PNG rows and the
 * device's work then overlap, as prefetch.h does for reading).  One band in
 * flight at a time; the maps and the band's parameters and flags are the
 * thread's until sv_postwrite_wait returns. */
#ifndef SV_POSTWRITE_H
#define SV_POSTWRITE_H

#include <stdint.h>

#include "bgtask.h"
#include "maps.h"

typedef struct {
    sv_maps *maps;
    int rows;
    const float *params;
    const uint32_t *flags;
    sv_bgtask task;          /* task.seconds: the last write's own time */
} sv_postwrite;

/* Starts writing `rows` rows of params and flags into maps. */
int sv_postwrite_start(sv_postwrite *pw, sv_maps *maps, int rows, const float *params,
                       const uint32_t *flags);
/* Waits for the write in flight, if any; 0, or -1 with its message. */
int sv_postwrite_wait(sv_postwrite *pw);

#endif
