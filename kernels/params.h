/* params.h: layout of the per-pixel parameter buffers shared by the synthetic
 * renderer, the estimate kernel and the host map writers.  Buffers are
 * structure-of-arrays: parameter j of pixel p lives at [j * npix + p], so
 * neighbouring work-items read neighbouring addresses. */
#ifndef SV_PARAMS_H
#define SV_PARAMS_H

#define SV_P_KD     0   /* kd, 3 slots (a gray capture uses slot 0) */
#define SV_P_KS     3   /* ks, 3 slots */
#define SV_P_AX     6   /* alpha_x (along phi_a), >= alpha_y */
#define SV_P_AY     7   /* alpha_y */
#define SV_P_P      8   /* exppow shape exponent (1 for the other distributions) */
#define SV_P_PHIA   9   /* anisotropy axis azimuth, radians, [0, pi) */
#define SV_P_THN   10   /* shading normal elevation, radians */
#define SV_P_PHIN  11   /* shading normal azimuth, radians, [0, 2 pi) */
#define SV_P_RESID 12   /* relative RMS residual of the model at these values */
#define SV_P_COUNT 13

/* Distributions (MODEL.md): the kernels get one as -DSV_DIST=... */
#define SV_DIST_GGX      0
#define SV_DIST_BECKMANN 1
#define SV_DIST_EXPPOW   2

/* Largest ring and capture the kernels are built for. */
#define SV_MAX_RING_N   64
#define SV_MAX_HARMONIC (SV_MAX_RING_N / 2)

#endif
