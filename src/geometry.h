/* geometry.h: the light directions of a capture's rings (MODEL.md, "Capture
 * geometry") and the tables the kernels use (kernels/capture.h). */
#ifndef SV_GEOMETRY_H
#define SV_GEOMETRY_H

#include "config.h"

typedef struct {
    int nrings, nimages, nharmonics;
    float *lights;     /* 4 per image: ix, iy, iz, ring */
    int *rings;        /* 4 per ring: N, first image, twiddle offset, first harmonic */
    float *twiddle;    /* 2 per entry: exp(+i m phi_j), m = 0..N/2, per ring */
    int ntwiddle;      /* entries */
} sv_geometry;

/* Azimuth of image k of a ring: phi0 + sense * 2 pi k / N, or as measured
 * ("azimuths"). */
double sv_ring_azimuth(const sv_ring *r, int k);
/* Elevation of image k of a ring: theta_i, or as measured ("elevations"). */
double sv_ring_elevation(const sv_ring *r, int k);
/* Image j of a ring's light direction, a unit vector (MODEL.md's i_k). */
void sv_ring_light(const sv_ring *r, int j, double l[3]);
/* The ring of image k (the rings take the images in turn) and, in *j, its
 * index within that ring. */
int sv_image_ring(const sv_ring *rings, int nrings, int k, int *j);
int sv_geometry_build(const sv_ring *rings, int nrings, sv_geometry *g);
void sv_geometry_free(sv_geometry *g);

#endif
