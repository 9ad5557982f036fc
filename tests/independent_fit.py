#!/usr/bin/python3
"""independent_fit.py DUMP MAX_RATIO MIN_FRACTION

An independent solver for the engine's fits (issue 3): for each pixel of a
tests/dump_pixels output, scipy's least_squares minimises the model of
MODEL.md -- implemented again here from the document, not taken from the
engine -- started at the ground truth.  The engine's final cost (its fitted
parameters, priced by this script's own model) must be at most MAX_RATIO
times scipy's on at least MIN_FRACTION of the pixels.  Prints the
distribution of the ratio."""
import sys
import numpy as np
from scipy.optimize import least_squares


def lam_ggx(vt, vb, vn, ax, ay):
    a2 = ((vt * ax) ** 2 + (vb * ay) ** 2) / vn ** 2
    return (-1 + np.sqrt(1 + a2)) / 2


def model(params, L, nch):
    """params: kd[nch], ks[nch], log ax, log ay, phi_a, theta_n, phi_n -> K x nch"""
    kd = params[:nch]
    ks = params[nch:2 * nch]
    ax, ay = np.exp(params[2 * nch]), np.exp(params[2 * nch + 1])
    pa, tn, pn = params[2 * nch + 2:2 * nch + 5]
    n = np.array([np.sin(tn) * np.cos(pn), np.sin(tn) * np.sin(pn), np.cos(tn)])
    t0 = np.array([np.cos(pa), np.sin(pa), 0.0])
    t = t0 - t0.dot(n) * n
    t /= np.linalg.norm(t)
    b = np.cross(n, t)
    o = np.array([0.0, 0.0, 1.0])
    h = L + o
    h /= np.linalg.norm(h, axis=1)[:, None]
    hn, ht, hb = h @ n, h @ t, h @ b
    ni, no = L @ n, o @ n
    x = ((ht / ax) ** 2 + (hb / ay) ** 2) / hn ** 2
    D = 1.0 / (np.pi * ax * ay * hn ** 4 * (1 + x) ** 2)
    G = 1.0 / (1 + lam_ggx(L @ t, L @ b, ni, ax, ay) + lam_ggx(t @ o, b @ o, no, ax, ay))
    spec = np.where(ni > 0, D * G / (4 * no), 0.0)
    diff = np.where(ni > 0, ni / np.pi, 0.0)
    return diff[:, None] * kd[None, :] + spec[:, None] * ks[None, :]


def to_params(v, nch):
    kd, ks = v[0:3][:nch], v[3:6][:nch]
    ax, ay, pa = v[6], v[7], v[8]
    n = v[9:12]
    return np.concatenate([kd, ks, [np.log(ax), np.log(ay), pa, np.arccos(min(n[2], 1.0)),
                                    np.arctan2(n[1], n[0])]])


def bounds(nch):
    """The bounds of MODEL.md on model()'s parameters: kd, ks >= 0,
    alpha_min = 0.01 <= alpha <= 1, theta_n <= 20 deg."""
    lo = np.concatenate([np.zeros(2 * nch), [np.log(0.01), np.log(0.01), -np.inf, 0.0, -np.inf]])
    hi = np.concatenate([np.full(2 * nch, np.inf), [0.0, 0.0, np.inf, np.radians(20), np.inf]])
    return lo, hi


def read(path):
    with open(path) as f:
        head = f.readline().split()
        K, nch = int(head[1]), int(head[3])
        L = np.array([[float(x) for x in f.readline().split()] for _ in range(K)])
        pixels = []
        while True:
            line = f.readline()
            if not line:
                break
            truth = np.array([float(x) for x in f.readline().split()[1:]])
            fit = np.array([float(x) for x in f.readline().split()[1:]])
            f.readline()
            s = np.array([[float(x) for x in f.readline().split()] for _ in range(K)])
            pixels.append((truth, fit, s))
    return L, nch, pixels


def main():
    L, nch, pixels = read(sys.argv[1])
    max_ratio, min_frac = float(sys.argv[2]), float(sys.argv[3])
    ratios = []
    for truth, fit, s in pixels:
        ok = np.isfinite(s)
        scale = np.mean(np.abs(s[ok]))

        def resid(p):
            return ((model(p, L, nch) - s)[ok]) / scale

        lo, hi = bounds(nch)
        x0 = np.clip(to_params(truth, nch), lo + 1e-9, hi - 1e-9)
        r = least_squares(resid, x0, bounds=(lo, hi), x_scale='jac', xtol=1e-12, ftol=1e-12, gtol=1e-12)
        c_ref = np.sum(r.fun ** 2)
        c_eng = np.sum(resid(to_params(fit, nch)) ** 2)
        ratios.append(c_eng / c_ref)
    ratios = np.array(ratios)
    frac = np.mean(ratios <= max_ratio)
    print("engine cost / scipy cost (from the truth) over %d pixels: median %.4f p95 %.4f worst %.4g; "
          "within %.2f: %.3f (need %.2f)" % (len(ratios), np.median(ratios), np.percentile(ratios, 95),
                                            ratios.max(), max_ratio, frac, min_frac))
    sys.exit(0 if frac >= min_frac else 1)


if __name__ == "__main__":
    main()
