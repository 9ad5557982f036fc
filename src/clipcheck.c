/* clipcheck.c: the spike at a channel's largest code (clipcheck.h). */
#include "clipcheck.h"
#include "msg.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MIN_COUNT = 64, SPIKE_RATIO = 16 };
enum { BIN_SHIFT = 12, NBINS = 0x7F800000u >> BIN_SHIFT };   /* the positive finite floats */

/* the call, for codes and floats alike */
static int spike(long at_top, long most, long total)
{
    return at_top >= MIN_COUNT && at_top * 10000.0 >= total && at_top >= SPIKE_RATIO * (double)most;
}

int sv_clip_plateau(const long *hist, int maxcode, int black, int saturation, sv_plateau *p)
{
    long total = 0;
    int top = -1;
    for (int c = 0; c <= maxcode; c++) {
        total += hist[c];
        if (hist[c])
            top = c;
    }
    /* at or above saturation the samples are masked already; at the black
     * level a pile is a dark region, not a clip */
    if (top <= black || top >= saturation || !spike(hist[top], 0, total))
        return 0;
    /* against the most crowded other code above black: a noise-free
     * synthetic capture's uniform regions put as many samples at each of
     * their codes as at the top one, and a capture's smooth tones spread
     * over many codes; a clip puts a whole highlight's worth at one */
    long most = 0;
    for (int c = top - 1; c > black; c--)
        most = hist[c] > most ? hist[c] : most;
    if (!spike(hist[top], most, total))
        return 0;
    p->code = top;
    p->value = 0;
    p->count = hist[top];
    p->most = most;
    p->total = total;
    return 1;
}

static uint32_t bin_of(float v)
{
    uint32_t u;
    memcpy(&u, &v, sizeof u);
    return u >> BIN_SHIFT;
}

int sv_float_clip_init(sv_float_clip *fc)
{
    memset(fc, 0, sizeof *fc);
    if (!(fc->bins = calloc(NBINS, sizeof *fc->bins)))
        return sv_error("out of memory for the clip check's %u bins", (unsigned)NBINS);
    return 0;
}

void sv_float_clip_add(sv_float_clip *fc, float v)
{
    fc->total++;
    if (!(v > 0.0f) || !isfinite(v))
        return;
    if (v > fc->top) {
        fc->top = v;
        fc->at_top = 1;
    } else if (v == fc->top) {
        fc->at_top++;
    }
    uint32_t *b = &fc->bins[bin_of(v)];
    *b += *b < UINT32_MAX;
}

int sv_float_clip_plateau(const sv_float_clip *fc, float saturation, sv_plateau *p)
{
    if (!fc->bins || !(fc->top > 0.0f) || !(fc->top < saturation) || !spike(fc->at_top, 0, fc->total))
        return 0;
    /* the top's own bin without the samples at the top */
    const uint32_t top_bin = bin_of(fc->top);
    long most = 0;
    for (uint32_t b = 0; b < NBINS; b++) {
        long n = (long)fc->bins[b] - (b == top_bin ? fc->at_top : 0);
        most = n > most ? n : most;
    }
    if (!spike(fc->at_top, most, fc->total))
        return 0;
    p->code = 0;
    p->value = fc->top;
    p->count = fc->at_top;
    p->most = most;
    p->total = fc->total;
    return 1;
}

void sv_float_clip_free(sv_float_clip *fc)
{
    free(fc->bins);
    fc->bins = NULL;
}
