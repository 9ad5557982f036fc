/* synthkernel.h: the arguments of kernels/synth.cl's sv_synth, which
 * renders the model at every sample of a band: `svbrdf synth` (with its
 * noise), `render --capture` and fit.outliers (without).  One place that
 * knows their order. */
#ifndef SV_SYNTHKERNEL_H
#define SV_SYNTHKERNEL_H

#include "clrt.h"

typedef struct {
    cl_mem params, lights, out;   /* the band's parameters, the lights (float4 each), the samples */
    int nimages, npix;
    cl_uint pixel_base, seed;     /* the noise's stream: the band's first pixel, the seed */
    float relative, shot;         /* the noise; 0, 0: none */
    cl_int4 at;                   /* where the band lies in the images (x, y, width, column) */
    cl_float4 near, cam;          /* near lights (distance, axis x, y) and camera (height, centre x, y),
                                   * pixels; distance 0: distant */
    cl_float8 lw;                 /* pixel -> the sample's point the lights see, 2x3 */
} sv_synth_args;

/* The identity of lw: the lights seen from the pixel itself. */
#define SV_SYNTH_LW_IDENTITY {{1, 0, 0, 0, 1, 0, 0, 0}}

/* Sets every argument of k (sv_synth) and runs it over a->npix work-items;
 * -1 with a message naming the kernel. */
int sv_synth_run(sv_cl *cl, cl_kernel k, const sv_synth_args *a);

#endif
