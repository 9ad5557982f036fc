/* lanes.h: several pixels per work-item, one per lane of a float vector.
 *
 * A CPU runs a work-item's floats in SIMD registers only when the code is
 * written in vectors: PoCL does not vectorise across work-items whose
 * loops run a different number of times (bench/simd.sh measured 5.5x at
 * 8 lanes on the trial cost alone).  So lm.cl is written once over vf, a
 * vector of SV_LANES floats (vi: its mask type), and every lane is a pixel
 * of its own; SV_LANES 1 makes vf a float and gives one pixel per
 * work-item, which is what a GPU wants (the host picks it from the
 * device's preferred float vector width, docs/fit.md "Lanes").
 *
 * Masks are what comparisons give: -1 (all bits) where true on a vector,
 * 1 on a scalar; a mask set lane by lane uses -1 (LANE_TRUE), true for
 * both.  A choice between lanes is always m ? a : b with m a mask, never
 * an if. */
#ifndef SV_LANES_H
#define SV_LANES_H

#include "sv_port.h"

#ifndef SV_LANES
#define SV_LANES 1
#endif

/* SV_DOUBLE (fit.precision "double", docs/fit.md "Precision"): the pixels
 * in double, one or 4 per work-item (a CPU's 256-bit registers hold 4), on
 * devices with cl_khr_fp64; the masks of double comparisons are longs.  sf
 * and si are the types of one lane of a vf and of a vi. */
#if defined(SV_DOUBLE) && SV_LANES != 1 && SV_LANES != 4
#error "SV_DOUBLE needs SV_LANES 1 or 4"
#endif
#if SV_LANES == 4 && defined(SV_DOUBLE)
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double4 vf;
typedef double sf;
typedef long4 vi;
typedef long si;
#define ANY(m) any(m)
#define VI_LOAD(a) convert_long4(vload4(0, a))
#define LANE_IDS ((long4)(0, 1, 2, 3))
#define VF_RUN(a) convert_double4(vload4(0, a))
#define VI_RUN_U8(a) convert_long4(vload4(0, a))
#define VF2_RUN(a, re, im) do { float8 v_ = vload8(0, a); *(re) = convert_double4(v_.even); *(im) = convert_double4(v_.odd); } while (0)
#elif SV_LANES == 1 && defined(SV_DOUBLE)
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
typedef double vf;
typedef double sf;
typedef int vi;
#define ANY(m) ((m) != 0)
#define VI_LOAD(a) ((a)[0])
#define LANE_IDS 0
#elif SV_LANES == 1
typedef float vf;
typedef int vi;
#define ANY(m) ((m) != 0)
#define VI_LOAD(a) ((a)[0])
#define LANE_IDS 0
#elif SV_LANES == 4
typedef float4 vf;
typedef int4 vi;
#define ANY(m) any(m)
#define VI_LOAD(a) vload4(0, a)
#define LANE_IDS ((int4)(0, 1, 2, 3))
#define VF_RUN(a) vload4(0, a)
#define VI_RUN_U8(a) convert_int4(vload4(0, a))
#define VF2_RUN(a, re, im) do { float8 v_ = vload8(0, a); *(re) = v_.even; *(im) = v_.odd; } while (0)
#elif SV_LANES == 8
typedef float8 vf;
typedef int8 vi;
#define ANY(m) any(m)
#define VI_LOAD(a) vload8(0, a)
#define LANE_IDS ((int8)(0, 1, 2, 3, 4, 5, 6, 7))
#define VF_RUN(a) vload8(0, a)
#define VI_RUN_U8(a) convert_int8(vload8(0, a))
#define VF2_RUN(a, re, im) do { float16 v_ = vload16(0, a); *(re) = v_.even; *(im) = v_.odd; } while (0)
#elif SV_LANES == 16
typedef float16 vf;
typedef int16 vi;
#define ANY(m) any(m)
#define VI_LOAD(a) vload16(0, a)
#define LANE_IDS ((int16)(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15))
#define VF_RUN(a) vload16(0, a)
#define VI_RUN_U8(a) convert_int16(vload16(0, a))
#define VF2_RUN(a, re, im) do { float16 v0_ = vload16(0, a), v1_ = vload16(1, a); \
        *(re) = (float16)(v0_.even, v1_.even); *(im) = (float16)(v0_.odd, v1_.odd); } while (0)
#else
#error "SV_LANES must be 1, 4, 8 or 16"
#endif

#ifndef SV_DOUBLE
typedef float sf;
#endif
#if !defined(SV_DOUBLE) || SV_LANES == 1
typedef int si;
#endif

#define LANE_TRUE (-1)
/* Lane l of a vf or vi lvalue (a scalar is its own lane 0). */
#define LF(v, l) (((sf *)&(v))[l])
#define LI(v, l) (((si *)&(v))[l])

/* The model and its derivatives in vf (model.h, dual.h). */
#define SV_F vf
#define SV_M vi
#define SV_REAL vf
#define SV_RMASK vi

/* a[base + pixel] for the pixel of every lane: one vector load where the
 * lanes hold consecutive pixels (the estimate's always, but for the last
 * work-item; the LM's when the queue handed them out in a row), else one
 * load per lane. */
#if SV_LANES == 1
SV_FN vf gather_f(__global const float *a, int base, vi pv) { return a[base + pv]; }
SV_FN vi gather_u8(__global const uchar *a, int base, vi pv) { return a[base + pv]; }
SV_FN void gather_f2(__global const float2 *a, int base, vi pv, vf *re, vf *im)
{
    float2 v = a[base + pv];
    *re = v.x;
    *im = v.y;
}
#else
SV_FN int lanes_in_a_row(vi pv)
{
    return all(pv == (vi)LI(pv, 0) + LANE_IDS);
}

SV_FN vf gather_f(__global const float *a, int base, vi pv)
{
    vf r;
    if (lanes_in_a_row(pv))
        return VF_RUN(a + base + LI(pv, 0));
    for (int l = 0; l < SV_LANES; l++)
        LF(r, l) = a[base + LI(pv, l)];
    return r;
}

SV_FN vi gather_u8(__global const uchar *a, int base, vi pv)
{
    vi r;
    if (lanes_in_a_row(pv))
        return VI_RUN_U8(a + base + LI(pv, 0));
    for (int l = 0; l < SV_LANES; l++)
        LI(r, l) = a[base + LI(pv, l)];
    return r;
}

SV_FN void gather_f2(__global const float2 *a, int base, vi pv, vf *re, vf *im)
{
    if (lanes_in_a_row(pv)) {
        VF2_RUN((__global const float *)(a + base + LI(pv, 0)), re, im);
        return;
    }
    for (int l = 0; l < SV_LANES; l++) {
        float2 v = a[base + LI(pv, l)];
        LF(*re, l) = v.x;
        LF(*im, l) = v.y;
    }
}
#endif

/* A mask true in lane l only. */
SV_FN vi lane_only(int l)
{
    vi m = (vi)0;
    LI(m, l) = LANE_TRUE;
    return m;
}

/* linfit.h's view of a pixel: the lanes' pixels pv. */
#ifndef SV_PIXEL_ARGS
#define SV_PIXEL_ARGS __global const float *samples, __global const uchar *mask, int npix, vi pv
#define SV_PIXEL_PASS samples, mask, npix, pv
#define SV_SAMPLE(k, c) gather_f(samples, ((k) * SV_NCH + (c)) * npix, pv)
#define SV_MASKBITS(k) gather_u8(mask, (k) * npix, pv)
#endif

#endif
