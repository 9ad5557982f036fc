/* srgb.h: the sRGB transfer (IEC 61966-2-1), both ways, for inputs
 * (capture.c), synthetic captures (synth.c) and pictures and textures
 * written for viewing (render.c, export.c). */
#ifndef SV_SRGB_H
#define SV_SRGB_H

#include <math.h>

static inline double sv_srgb_encode(double v)
{
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

static inline double sv_srgb_decode(double v)
{
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

#endif
