/* nearlight.c: lights near the sample (nearlight.h). */
#include "nearlight.h"

#include <math.h>

double sv_near_light(const double l[3], double d, int w, int h, int x, int y, double i[3])
{
    /* the pixel's centre from the images' centre, +y up (MODEL.md's frame) */
    const double px = x + 0.5 - 0.5 * w, py = 0.5 * h - (y + 0.5);
    const double vx = d * l[0] - px, vy = d * l[1] - py, vz = d * l[2];
    const double r2 = vx * vx + vy * vy + vz * vz, r = sqrt(r2);
    i[0] = vx / r;
    i[1] = vy / r;
    i[2] = vz / r;
    return d * d / r2;
}
