/* nearlight.h: lights near the sample (light_distance; docs/model.md, "A
 * near light"), on the host: where the rig's axis meets the sample, which
 * way a pixel sees a light and how much of it reaches the pixel.  The
 * kernels' side is model.h's sv_near_dir. */
#ifndef SV_NEARLIGHT_H
#define SV_NEARLIGHT_H

#include <stddef.h>

/* The rig's axis on the sample, c, in the pixel coordinates of w x h
 * images (x right, y down from the top-left corner, pixel (x, y) covering
 * [x, x + 1) x [y, y + 1)): the configuration's light_centre GIVEN, or,
 * where it is NaN, the images' centre (w / 2, h / 2).  -1 where GIVEN
 * lies outside the images. */
int sv_near_centre(const double given[2], int w, int h, double c[2]);

/* What messages call that point and the keys that place it: "the images'
 * centre", or "the rig's axis at (x, y) (light_centre)" where GIVEN places
 * it; with DISTANCE, for near lights, light_distance named too ("the
 * images' centre (light_distance)", "... (light_distance, light_centre)").
 * In buf (n bytes). */
const char *sv_near_centre_text(const double given[2], int distance, char *buf, size_t n);

/* A light whose direction from the axis point c is l (a ring's unit
 * vector) stands d pixels from it; pixel (x, y) (row 0 at the top) sees it
 * along i (unit), and receives d^2 / |d l - P|^2 of what c does:
 * returned. */
double sv_near_light(const double l[3], double d, const double c[2], int x, int y, double i[3]);
/* The same at a point (u, v) of the sample in those coordinates (pixel
 * (x, y)'s centre is (x + 0.5, y + 0.5)): where an image taken by a moved
 * camera shows a sample point between the reference's pixel centres. */
double sv_near_light_at(const double l[3], double d, const double c[2], double u, double v, double i[3]);

/* A camera near the sample (camera_distance; docs/model.md, "A near
 * camera"): its centre of projection dc pixels above the centre of the
 * w x h images sees pixel (x, y) (row 0 at the top) along o (unit, from
 * the pixel to the camera). */
void sv_camera_view(double dc, int w, int h, int x, int y, double o[3]);

#endif
