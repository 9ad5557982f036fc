#!/bin/sh
# The full fit on a noise-free one-ring capture (N = 20, theta_i 45, GGX,
# tilt up to 15 deg) reproduces its input and finds phi_a and the normal.
# Issue 3 asks for 99% of pixels within 1e-3 relative RMS, phi_a within
# 0.05 deg and the normal within 0.1 deg (measured: 99.4%, 99.4%, 99.1%).
# Beckmann and exppow fall short and are reported in docs/fit.md.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 100, "height": 100, "seed": 7,
 "rings": [{"theta_i": 45, "n": 20}], "distribution": "ggx", "population": {"tilt_max": 15},
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit" "$SVBRDF" fit c/fit.json
grep "^fit:" err.txt | tail -3
"$TOOLS/relight_check" c/maps c/truth --rings c/fit.json --frac-within 1e-3 0.99 &&
    pass "signal reproduced" || fail "signal reproduced"
"$TOOLS/mapstat" angle-pi c/maps/phi_a.exr c/truth/phi_a.exr --frac-within 0.05 0.99 &&
    pass "phi_a" || fail "phi_a"
"$TOOLS/mapstat" normal c/maps/normal.exr c/truth/normal.exr --frac-within 0.1 0.99 &&
    pass "normal" || fail "normal"
finish
