#!/usr/bin/python3
"""sigma_oracle.py DUMP [SAMPLE [DRAWS [SEED]]]

What the best possible sigma_alpha_x could flag on a one-ring capture
(issue 3's check "sigma_alpha_x / alpha_x > 0.1 marks at least 90% of the
pixels relit worse than 10%").  DUMP is tests/dump_pixels' output for a
GGX capture: the capture's samples, the fitted and the true parameters.

The pixels whose fitted parameters relight more than 10% away from the
truth's rendering (relative RMS over issue 3's 48 lights, view along +z)
are found with tests/independent_fit.py's model of MODEL.md.  For a random
SAMPLE of them (default 200), DRAWS (default 30) fresh captures of the true
parameters, with synth's relative noise (1% of each channel's mean over the
capture), are each fitted by scipy's least_squares from the truth within
MODEL.md's bounds: on the data alone, then from there with the one-ring
rule's prior added (fit.one_ring_rule's defaults).  The spread of
log alpha_x over the draws is the fit's own spread at the truth: the figure
that an honest sigma_alpha_x / alpha_x estimates, here without the noise of
estimating it from one capture.  Prints, for the data-only fit (standard
deviation, and half the 16-84% range) and for the rule's, the fraction of
the sample where that spread exceeds 0.1, with its binomial standard error.
About half a second a draw: 100 pixels of 25 draws take some 15 minutes on
one core."""
import os
import sys

import numpy as np
from scipy.optimize import least_squares

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from independent_fit import bounds, model, read, to_params  # noqa: E402

NOISE = 0.01
RULE_ALPHA, RULE_WEIGHT = 0.35, 1.0  # fit.one_ring_rule's defaults (0.2 until session 36)


def relight_lights():
    els = np.radians([15, 30, 60, 75])
    azs = np.radians(np.arange(12) * 30)
    return np.array([[np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)] for e in els for a in azs])


def spread_at_truth(x_true, L, nch, ok, rng, draws, rule_alpha, rule_weight):
    """log alpha_x's spread over DRAWS noisy captures of x_true: the
    standard deviation and the half-width of its 16-84% range for the fit
    on the data alone, and the standard deviation for the fit with the
    one-ring rule's prior (docs/fit.md: weight times the data-only fit's
    relative RMS residual, on log sqrt(alpha_x alpha_y) - log alpha)."""
    clean = model(x_true, L, nch)
    mean_c = np.array([np.mean(clean[ok[:, c], c]) for c in range(nch)])
    scale = np.mean(np.abs(clean[ok]))
    rows = ok.sum()
    lo, hi = bounds(nch)
    x0 = np.clip(x_true, lo + 1e-9, hi - 1e-9)
    lax = 2 * nch
    data, rule = [], []
    for _ in range(draws):
        y = clean + NOISE * mean_c[None, :] * rng.standard_normal(clean.shape)

        def resid(p):
            return ((model(p, L, nch) - y)[ok]) / scale

        r = least_squares(resid, x0, bounds=(lo, hi), x_scale='jac', xtol=1e-12, ftol=1e-12, gtol=1e-12)
        data.append(r.x[lax])
        pw = rule_weight * np.sqrt(np.sum(r.fun ** 2) / rows)

        def resid_rule(p):
            return np.append(resid(p), pw * (0.5 * (p[lax] + p[lax + 1]) - np.log(rule_alpha)))

        x1 = np.clip(r.x, lo + 1e-9, hi - 1e-9)
        r = least_squares(resid_rule, x1, bounds=(lo, hi), x_scale='jac', xtol=1e-12, ftol=1e-12, gtol=1e-12)
        rule.append(r.x[lax])
    p16, p84 = np.percentile(data, [16, 84])
    return np.std(data), 0.5 * (p84 - p16), np.std(rule)


def main():
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) >= 2 else 2)
    sample = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    draws = int(sys.argv[3]) if len(sys.argv) > 3 else 30
    rng = np.random.default_rng(int(sys.argv[4]) if len(sys.argv) > 4 else 1)
    L, nch, pixels = read(sys.argv[1])
    RL = relight_lights()
    relit = []
    for truth, fit, _ in pixels:
        rt = model(to_params(truth, nch), RL, nch)
        rf = model(to_params(fit, nch), RL, nch)
        relit.append(np.sqrt(np.mean((rf - rt) ** 2)) / np.mean(np.abs(rt)))
    bad = np.flatnonzero(np.array(relit) > 0.1)
    if len(bad) == 0:
        print("no pixel is relit worse than 10%")
        return
    pick = rng.choice(bad, min(sample, len(bad)), replace=False)
    spread = np.array([spread_at_truth(to_params(pixels[i][0], nch), L, nch, np.isfinite(pixels[i][2]), rng, draws,
                                       RULE_ALPHA, RULE_WEIGHT) for i in pick])
    print("pixels relit worse than 10%%: %d of %d; sampled %d, %d noise draws each" %
          (len(bad), len(pixels), len(pick), draws))
    for j, what in enumerate(["data only, standard deviation", "data only, half 16-84% range",
                              "with the one-ring rule, standard deviation"]):
        s = spread[:, j]
        frac = np.mean(s > 0.1)
        print("spread of log alpha_x at the truth, %s: median %.3f, p10 %.3f, p90 %.3f; above 0.1 "
              "(what an exact sigma_alpha_x / alpha_x > 0.1 would flag): %.1f%% +- %.1f%%" %
              (what, np.median(s), np.percentile(s, 10), np.percentile(s, 90), 100 * frac,
               100 * np.sqrt(frac * (1 - frac) / len(pick))))


if __name__ == "__main__":
    main()
