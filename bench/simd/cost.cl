/* bench/simd/cost.cl: the trial cost of one LM iteration (MODEL.md's GGX
 * lobe, Smith masking, 20 lights, view along z), written once for W pixels
 * per work-item in floatW lanes (W = 1: one pixel, as kernels/lm.cl is
 * written today).  A proxy for kernels/lm_costs.h's cost_full, to measure what
 * float SIMD across pixels gains under PoCL, where a kernel with loops of
 * data-dependent length is not vectorised across work-items. */
#ifndef W
#define W 1
#endif
#if W == 1
typedef float F;
#define LOAD(base, p) ((base)[p])
#define STORE(v, base, p) ((base)[p] = (v))
#else
#define CAT(a, b) a##b
#define XCAT(a, b) CAT(a, b)
typedef XCAT(float, W) F;
#define LOAD(base, p) XCAT(vload, W)(0, (base) + (p))
#define STORE(v, base, p) XCAT(vstore, W)((v), 0, (base) + (p))
#endif

typedef struct { F x, y, z; } V3;
V3 v3(F x, F y, F z) { V3 v; v.x = x; v.y = y; v.z = z; return v; }
F dot3(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 unit(V3 a) { F s = rsqrt(dot3(a, a)); return v3(a.x * s, a.y * s, a.z * s); }
F smith_lambda(F vn, F vt, F vb)
{
    F a2 = (vt * vt + vb * vb) / (vn * vn);
    return 0.5f * (-1.0f + sqrt(1.0f + a2));
}

/* par: phi_a, gx, gy, alpha_x, alpha_y, kd, log ks planes of npix each;
 * samples: nimg planes; out: each pixel's cost summed over reps slightly
 * different phi_a (so that no evaluation can be hoisted). */
__kernel void cost(__global const float *samples, __global const float4 *lights,
                   __global const float *par, __global float *out, int npix, int nimg, int reps)
{
    int p = get_global_id(0) * W;
    F phia = LOAD(par, p), gx = LOAD(par + npix, p), gy = LOAD(par + 2 * npix, p);
    F ax = LOAD(par + 3 * npix, p), ay = LOAD(par + 4 * npix, p);
    F kd = LOAD(par + 5 * npix, p), ks = exp(LOAD(par + 6 * npix, p));
    F total = 0.0f;
    for (int r = 0; r < reps; r++) {
        F ph = phia + 0.001f * (float)r;
        V3 n = unit(v3(gx, gy, 1.0f));
        V3 t0 = v3(cos(ph), sin(ph), 0.0f);
        F d0 = dot3(t0, n);
        V3 t = unit(v3(t0.x - d0 * n.x, t0.y - d0 * n.y, t0.z - d0 * n.z));
        V3 b = v3(n.y * t.z - n.z * t.y, n.z * t.x - n.x * t.z, n.x * t.y - n.y * t.x);
        F lam_o = smith_lambda(n.z, t.z * ax, b.z * ay);
        F cost = 0.0f;
        for (int k = 0; k < nimg; k++) {
            float4 l = lights[k];
            V3 i = v3(l.x, l.y, l.z);
            F ni = dot3(n, i);
            V3 h = unit(v3(l.x, l.y, l.z + 1.0f));
            F hn = dot3(h, n), ht = dot3(h, t) / ax, hb = dot3(h, b) / ay;
            F hn2 = hn * hn, q = 1.0f + (ht * ht + hb * hb) / hn2;
            F D = 1.0f / (3.14159265f * ax * ay * hn2 * hn2 * q * q);
            F G = 1.0f / (1.0f + smith_lambda(ni, dot3(i, t) * ax, dot3(i, b) * ay) + lam_o);
            F ws = ni > 0.0f && hn > 0.0f ? D * G / (4.0f * n.z) : 0.0f;
            F wd = ni > 0.0f ? ni / 3.14159265f : 0.0f;
            F e = wd * kd + ws * ks - LOAD(samples + k * npix, p);
            cost += e * e;
        }
        total += cost;
    }
    STORE(total, out, p);
}
