/* nearlight.h: lights near the sample (light_distance; docs/model.md, "A
 * near light"), on the host: which way a pixel sees a light and how much of
 * it reaches the pixel.  The kernels' side is model.h's sv_near_dir. */
#ifndef SV_NEARLIGHT_H
#define SV_NEARLIGHT_H

/* A light whose direction from the images' centre is l (a ring's unit
 * vector) stands d pixels from it; pixel (x, y) of a w x h image (row 0
 * at the top) sees it along i (unit), and receives d^2 / |d l - P|^2 of
 * what the centre does: returned. */
double sv_near_light(const double l[3], double d, int w, int h, int x, int y, double i[3]);

#endif
