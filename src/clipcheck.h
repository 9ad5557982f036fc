/* clipcheck.h: finds highlights clipped below saturation_level.  A sensor
 * or a raw converter that clips at a code below the largest one (a 12-bit
 * raw scaled into 16 bits clips at 65520, many converters at a white level
 * of their own) leaves its clipped samples unmasked, and the fit takes them
 * as data: lobes too broad and too dim.  Such a clip shows in the codes a
 * channel holds as a spike at its largest code: far more samples there than
 * at any other code. */
#ifndef SV_CLIPCHECK_H
#define SV_CLIPCHECK_H

typedef struct {
    int code;        /* the channel's largest code, where the samples pile up */
    long count;      /* samples at it */
    long most;       /* the largest count at any other code above black */
    long total;      /* samples of the channel counted */
} sv_plateau;

/* hist[code] for code 0..maxcode: one channel's samples (opaque ones) by
 * code.  Returns 1 and fills *p where its largest code lies above black and
 * below saturation and holds a spike (at least 64 samples, 1e-4 of the
 * channel's, and 16 times as many as any other code above black), 0 where
 * not. */
int sv_clip_plateau(const long *hist, int maxcode, int black, int saturation, sv_plateau *p);

#endif
