/* sv_port.h: the few definitions that let the same C compile as OpenCL C
 * (kernels) and as C99 on the host (unit tests call the very code the
 * kernels run).  Everything is float on both sides, and every literal carries
 * an 'f' suffix: some devices (rusticl on llvmpipe) have no double at all.
 * Where SV_DOUBLE asks for double (lanes.h, synth.cl) the numbers of a pixel
 * are double and the constants given to fmax, fmin, clamp and fmod are cast
 * to their type, as those have no mixed double-float form. */
#ifndef SV_PORT_H
#define SV_PORT_H

#ifdef __OPENCL_VERSION__
#define SV_FN
#define SV_GLOBAL __global
/* Loops over a fixed handful (derivatives, channels, unknowns) unrolled, so
 * that their arrays live in registers: PoCL left them in loops over the
 * stack once the numbers were vectors (lm.cl ran 2.8x faster unrolled). */
#define SV_UNROLL _Pragma("unroll")
#else
#include <tgmath.h>
#include <stdint.h>
#define SV_FN static inline
#define SV_GLOBAL
#define SV_UNROLL
typedef uint32_t uint;
#endif

#define SV_PI 3.14159265358979323846f

#endif
