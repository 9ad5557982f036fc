#!/bin/sh
# The Fourier estimate of phi_a (beta_2 / 2) on noise-free synthetic captures
# with flat normals, GGX, theta_i = 45 deg, alpha_y in [0.05, 0.5],
# alpha_x/alpha_y in [1.25, 4]:
#   N = 20: within 0.5 deg of the truth on >= 99% of pixels;
#   N = 10, alpha_y in [0.15, 0.5]: median error <= 1 deg.
. "$SRCDIR/tests/lib.sh"

cat >n20.json <<'JSON'
{"scene": "population", "width": 160, "height": 100, "seed": 3,
 "rings": [{"theta_i": 45, "n": 20, "phi0": 7}], "distribution": "ggx",
 "population": {"alpha_y": [0.05, 0.5], "anisotropy": [1.25, 4], "peak_ratio": [1, 10]},
 "output": {"folder": "n20", "formats": ["exr"]}}
JSON
cat >n10.json <<'JSON'
{"scene": "population", "width": 160, "height": 100, "seed": 4,
 "rings": [{"theta_i": 45, "n": 10, "phi0": -20, "sense": -1}], "distribution": "ggx",
 "population": {"alpha_y": [0.15, 0.5], "anisotropy": [1.25, 4], "peak_ratio": [1, 10]},
 "output": {"folder": "n10", "formats": ["exr"]}}
JSON
for n in n20 n10; do
    run_ok "synth $n" "$SVBRDF" synth --quiet $n.json
    run_ok "fit $n" "$SVBRDF" fit --quiet --estimate-only $n/fit.json
done
if "$TOOLS/mapstat" angle-pi n20/maps/phi_a.exr n20/truth/phi_a.exr --frac-within 0.5 0.99; then
    pass "N = 20: phi_a within 0.5 deg on >= 99%"
else
    fail "N = 20: phi_a accuracy"
fi
if "$TOOLS/mapstat" angle-pi n10/maps/phi_a.exr n10/truth/phi_a.exr --median-max 1.0; then
    pass "N = 10: phi_a median error <= 1 deg"
else
    fail "N = 10: phi_a accuracy"
fi
finish
