/* clipcheck.c: the spike at a channel's largest code (clipcheck.h). */
#include "clipcheck.h"

enum { MIN_COUNT = 64, SPIKE_RATIO = 16 };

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
    if (top <= black || top >= saturation || hist[top] < MIN_COUNT || hist[top] * 10000.0 < total)
        return 0;
    /* against the most crowded other code above black: a noise-free
     * synthetic capture's uniform regions put as many samples at each of
     * their codes as at the top one, and a capture's smooth tones spread
     * over many codes; a clip puts a whole highlight's worth at one */
    long most = 0;
    for (int c = top - 1; c > black; c--)
        most = hist[c] > most ? hist[c] : most;
    if (hist[top] < SPIKE_RATIO * most)
        return 0;
    p->code = top;
    p->count = hist[top];
    p->most = most;
    p->total = total;
    return 1;
}
