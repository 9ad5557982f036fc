#!/usr/bin/python3
"""relight_sigma.py DUMP MEDIAN_MAX P99_MAX

Checks the engine's sigma_relight map (docs/fit.md, "Uncertainty") against
a computation of its own: for each pixel of a tests/dump_pixels output (GGX,
fitted maps with sigma_relight), the covariance of the unknowns from the
data alone -- s^2 (J^T J)^-1 with J by central differences of this script's
own implementation of MODEL.md and s^2 = SSR / (rows - unknowns) -- carried
to the rendering under the 48 lights of issue 3's relighting check (polar
angles 15, 30, 60, 75 degrees, twelve azimuths each, view +z), RMS over the
lights and channels, divided by the rendering's mean.  The relative
difference |engine / this - 1| must have a median <= MEDIAN_MAX and a 99th
percentile <= P99_MAX.  The unknowns here are kd, log ks, log alpha_x,
log alpha_y, phi_a and the normal's slopes; the engine's own choice of
unknowns gives the same first-order propagation (it is a property of the
rendering, not of how the lobe is written down).

Compared where this script's sigma_relight is below 1 (a relit error within
100%: beyond that the ridge is so flat that J^T J's condition number reaches
1e9-1e10, and the engine's float Cholesky gives the order of magnitude
only); over every pixel, the flag relight_uncertain (sigma_relight > 0.1)
must agree on at least 99%."""
import sys
import numpy as np


def read(path):
    with open(path) as f:
        head = f.readline().split()
        K, nch = int(head[1]), int(head[3])
        L = np.array([[float(x) for x in f.readline().split()] for _ in range(K)])
        truth, fit, samples = [], [], []
        while True:
            if not f.readline():
                break
            truth.append([float(x) for x in f.readline().split()[1:]])
            fit.append([float(x) for x in f.readline().split()[1:]])
            f.readline()
            samples.append([[float(x) for x in f.readline().split()] for _ in range(K)])
    return L, nch, np.array(fit), np.array(samples)


def smith(vt, vb, vn, ax, ay):
    a2 = ((vt * ax) ** 2 + (vb * ay) ** 2) / vn ** 2
    return (-1 + np.sqrt(1 + a2)) / 2


def render(q, lights, nch):
    """q: P x (2 nch + 5) unknowns -> P x K x nch values of max(0, n.i) f(i, +z)."""
    kd, ks = q[:, :nch], np.exp(q[:, nch:2 * nch])
    ax, ay, pa = np.exp(q[:, 2 * nch])[:, None], np.exp(q[:, 2 * nch + 1])[:, None], q[:, 2 * nch + 2]
    n = np.stack([-q[:, 2 * nch + 3], -q[:, 2 * nch + 4], np.ones(len(q))], 1)
    n /= np.linalg.norm(n, axis=1)[:, None]
    t0 = np.stack([np.cos(pa), np.sin(pa), np.zeros(len(q))], 1)
    t = t0 - (t0 * n).sum(1)[:, None] * n
    t /= np.linalg.norm(t, axis=1)[:, None]
    b = np.cross(n, t)
    h = lights + np.array([0.0, 0.0, 1.0])
    h /= np.linalg.norm(h, axis=1)[:, None]
    hn, ht, hb = n @ h.T, t @ h.T, b @ h.T
    ni, no = n @ lights.T, n[:, 2:3]
    x = ((ht / ax) ** 2 + (hb / ay) ** 2) / hn ** 2
    D = 1 / (np.pi * ax * ay * hn ** 4 * (1 + x) ** 2)
    G = 1 / (1 + smith(t @ lights.T, b @ lights.T, ni, ax, ay) + smith(t[:, 2:3], b[:, 2:3], no, ax, ay))
    lit = ni > 0
    spec = np.where(lit, D * G / (4 * no), 0.0)
    diff = np.where(lit, ni / np.pi, 0.0)
    return diff[:, :, None] * kd[:, None, :] + spec[:, :, None] * ks[:, None, :]


def jacobian(q, lights, nch):
    cols = []
    for j in range(q.shape[1]):
        e = np.zeros(q.shape[1])
        e[j] = 1e-6
        cols.append(((render(q + e, lights, nch) - render(q - e, lights, nch)) / 2e-6).reshape(len(q), -1))
    return np.stack(cols, 2)


def main():
    L, nch, fit, samples = read(sys.argv[1])
    median_max, p99_max = float(sys.argv[2]), float(sys.argv[3])
    if fit.shape[1] < 14:
        print("the dump has no sigma_relight (no sigma_relight.exr in the fit folder)")
        sys.exit(1)
    n = fit[:, 9:12]
    q = np.concatenate([fit[:, 0:3][:, :nch], np.log(np.maximum(fit[:, 3:6][:, :nch], 1e-30)),
                        np.log(fit[:, 6:8]), fit[:, 8:9], -n[:, 0:1] / n[:, 2:3], -n[:, 1:2] / n[:, 2:3]], 1)
    engine = fit[:, 13]
    ok = np.isfinite(samples).reshape(len(q), -1)
    y = np.where(ok, samples.reshape(len(q), -1), 0.0)
    J = jacobian(q, L, nch) * ok[:, :, None]
    r = (render(q, L, nch).reshape(len(q), -1) - y) * ok
    unknowns = q.shape[1]
    s2 = (r ** 2).sum(1) / np.maximum(ok.sum(1) - unknowns, 1)
    A = np.einsum('pri,prj->pij', J, J)
    d = np.sqrt(np.maximum(np.einsum('pii->pi', A), 1e-300))
    cov = np.linalg.pinv(A / d[:, :, None] / d[:, None, :]) / d[:, :, None] / d[:, None, :] * s2[:, None, None]
    relit = np.array([[np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)]
                      for th in np.radians([15, 30, 60, 75]) for ph in np.arange(12) * np.pi / 6])
    g = jacobian(q, relit, nch)
    var = np.einsum('pki,pij,pkj->pk', g, cov, g).mean(1)
    mine = np.sqrt(np.maximum(var, 0)) / render(q, relit, nch).reshape(len(q), -1).mean(1)
    known = engine < 1000
    sharp = known & (mine < 1)
    diff = np.abs(engine[sharp] / mine[sharp] - 1)
    med, p99 = np.median(diff), np.percentile(diff, 99)
    agree = np.mean((engine > 0.1) == (mine > 0.1))
    print("sigma_relight, engine against this script: median %.4f; where below 1 (%d of %d pixels, %d unknown "
          "to the engine): |ratio - 1| median %.5f p99 %.4f worst %.3g (need <= %g, <= %g); the flag "
          "(> 0.1) agrees on %.2f%% (need 99%%)" % (np.median(mine), sharp.sum(), len(q), (~known).sum(), med,
                                                     p99, diff.max(), median_max, p99_max, 100 * agree))
    sys.exit(0 if sharp.sum() > 0.5 * len(q) and med <= median_max and p99 <= p99_max and agree >= 0.99
             else 1)

main()
