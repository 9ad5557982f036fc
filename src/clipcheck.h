/* clipcheck.h: finds highlights clipped below saturation_level.  A sensor
 * or a raw converter that clips at a code below the largest one (a 12-bit
 * raw scaled into 16 bits clips at 65520, many converters at a white level
 * of their own) leaves its clipped samples unmasked, and the fit takes them
 * as data: lobes too broad and too dim.  Such a clip shows in the codes a
 * channel holds as a spike at its largest code: far more samples there than
 * at any other code. */
#ifndef SV_CLIPCHECK_H
#define SV_CLIPCHECK_H

#include <stdint.h>

typedef struct {
    int code;        /* the channel's largest code, where the samples pile up */
    double value;    /* float images: the largest value (code is 0) */
    long count;      /* samples at it */
    long most;       /* the largest count at any other code above black (float
                      * images: in any bin of 2^-11 relative width above 0) */
    long total;      /* samples of the channel counted */
} sv_plateau;

/* A float image's channel: its largest value, the samples exactly at it,
 * and the positive values by bin (the float's bits above the lowest 12:
 * 11 bits of mantissa, bins 2^-11 of the value wide, as fine as 16-bit
 * codes are near a quarter of full scale). */
typedef struct {
    float top;
    long at_top, total;
    uint32_t *bins;
} sv_float_clip;

int sv_float_clip_init(sv_float_clip *fc);   /* 0, or -1 (out of memory) */
void sv_float_clip_add(sv_float_clip *fc, float v);
/* As sv_clip_plateau, for the samples added: the spike at the largest value
 * (above 0, below saturation), against the most crowded bin of the others. */
int sv_float_clip_plateau(const sv_float_clip *fc, float saturation, sv_plateau *p);
void sv_float_clip_free(sv_float_clip *fc);

/* hist[code] for code 0..maxcode: one channel's samples (opaque ones) by
 * code.  Returns 1 and fills *p where its largest code lies above black and
 * below saturation and holds a spike (at least 64 samples, 1e-4 of the
 * channel's, and 16 times as many as any other code above black), 0 where
 * not. */
int sv_clip_plateau(const long *hist, int maxcode, int black, int saturation, sv_plateau *p);

#endif
