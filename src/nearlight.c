/* nearlight.c: lights near the sample (nearlight.h). */
#include "nearlight.h"
#include "msg.h"

#include <math.h>
#include <stdio.h>

int sv_near_centre(const double given[2], int w, int h, double c[2])
{
    if (isnan(given[0])) {
        c[0] = 0.5 * w;
        c[1] = 0.5 * h;
        return 0;
    }
    if (!(given[0] >= 0 && given[0] <= w && given[1] >= 0 && given[1] <= h))
        return sv_error("light_centre: (%g, %g) lies outside the %d x %d images (pixels, x right, y down "
                        "from the top-left corner)", given[0], given[1], w, h);
    c[0] = given[0];
    c[1] = given[1];
    return 0;
}

const char *sv_near_centre_text(const double given[2], int distance, char *buf, size_t n)
{
    if (isnan(given[0]))
        snprintf(buf, n, "the images' centre%s", distance ? " (light_distance)" : "");
    else
        snprintf(buf, n, "the rig's axis at (%g, %g) (%slight_centre)", given[0], given[1],
                 distance ? "light_distance, " : "");
    return buf;
}

void sv_camera_view(double dc, int w, int h, int x, int y, double o[3])
{
    const double px = x + 0.5 - 0.5 * w, py = 0.5 * h - (y + 0.5);   /* from the centre, +y up */
    const double r = sqrt(px * px + py * py + dc * dc);
    o[0] = -px / r;
    o[1] = -py / r;
    o[2] = dc / r;
}

double sv_near_light(const double l[3], double d, const double c[2], int x, int y, double i[3])
{
    return sv_near_light_at(l, d, c, x + 0.5, y + 0.5, i);
}

double sv_near_light_at(const double l[3], double d, const double c[2], double u, double v, double i[3])
{
    /* the point from the axis, +y up (MODEL.md's frame) */
    const double px = u - c[0], py = c[1] - v;
    const double vx = d * l[0] - px, vy = d * l[1] - py, vz = d * l[2];
    const double r2 = vx * vx + vy * vy + vz * vz, r = sqrt(r2);
    i[0] = vx / r;
    i[1] = vy / r;
    i[2] = vz / r;
    return d * d / r2;
}
