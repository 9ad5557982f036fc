#!/bin/sh
# The full fit on a two-ring capture (theta_i 30 and 60 deg, N = 10 each),
# GGX, 1% noise, tilt up to 15 deg (issue 3):
#   alpha_x, alpha_y: median relative error <= 1%, p95 <= 5%;
#   ks median <= 2%, kd median <= 3%;
#   honest standard errors: 85% to 99% of pixels have |alpha_x error| <= 2 sigma;
#   relit under lights the capture never had: median <= 1%, p95 <= 5%.
# And two rings of 5 images each, the fewest a ring may have (docs/fit.md,
# "What a capture needs"), noise-free: phi_a within 0.05 deg, the normal
# within 0.1 deg, alpha_x within 1%, the capture's signal within 1e-3 and
# the material relit under new lights within 1% on 99% of the pixels.  And,
# at the other end, one noise-free ring of 90 (more than the kernels' usual
# 64: they are built for the capture's largest ring), phi_a, the normal and
# the signal held to the same bounds.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 100, "height": 100, "seed": 22,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}], "distribution": "ggx",
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit" "$SVBRDF" fit c/fit.json
grep "^fit:" err.txt | tail -3
for q in alpha_x alpha_y; do
    "$TOOLS/mapstat" relative c/maps/$q.exr c/truth/$q.exr --median-max 0.01 --p95-max 0.05 &&
        pass "$q" || fail "$q"
done
for ch in R G B; do
    "$TOOLS/mapstat" relative c/maps/ks.exr c/truth/ks.exr --channel $ch --median-max 0.02 && pass "ks $ch" || fail "ks $ch"
    "$TOOLS/mapstat" relative c/maps/kd.exr c/truth/kd.exr --channel $ch --median-max 0.03 && pass "kd $ch" || fail "kd $ch"
done
"$TOOLS/mapstat" sigma c/maps/alpha_x.exr c/truth/alpha_x.exr --sigma c/maps/sigma_alpha_x.exr --coverage 2 0.85 0.99 &&
    pass "sigma(alpha_x) is honest" || fail "sigma(alpha_x)"
"$TOOLS/relight_check" c/maps c/truth --relight --median-max 0.01 --p95-max 0.05 &&
    pass "relighting" || fail "relighting"
# reported (docs/fit.md): how the relight_uncertain flag and sigma_relight
# do where the capture determines everything
"$TOOLS/relight_check" c/maps c/truth --relight --relight-flag-coverage 0.1 0 --relight-sigma-within 0 1 | tail -2

cat >s5.json <<'JSON'
{"scene": "population", "width": 100, "height": 100, "seed": 22,
 "rings": [{"theta_i": 30, "n": 5}, {"theta_i": 60, "n": 5, "phi0": 15}], "distribution": "ggx",
 "population": {"tilt_max": 15}, "output": {"folder": "c5", "formats": ["exr"]}}
JSON
run_ok "synth, two rings of 5" "$SVBRDF" synth --quiet s5.json
run_ok "fit, two rings of 5" "$SVBRDF" fit c5/fit.json
grep "^fit:" err.txt | tail -2
"$TOOLS/mapstat" angle-pi c5/maps/phi_a.exr c5/truth/phi_a.exr --frac-within 0.05 0.99 &&
    pass "two rings of 5: phi_a" || fail "two rings of 5: phi_a"
"$TOOLS/mapstat" normal c5/maps/normal.exr c5/truth/normal.exr --frac-within 0.1 0.99 &&
    pass "two rings of 5: normal" || fail "two rings of 5: normal"
"$TOOLS/mapstat" relative c5/maps/alpha_x.exr c5/truth/alpha_x.exr --frac-within 0.01 0.99 &&
    pass "two rings of 5: alpha_x" || fail "two rings of 5: alpha_x"
"$TOOLS/relight_check" c5/maps c5/truth --rings c5/fit.json --frac-within 1e-3 0.99 &&
    pass "two rings of 5: signal" || fail "two rings of 5: signal"
"$TOOLS/relight_check" c5/maps c5/truth --relight --frac-within 0.01 0.99 &&
    pass "two rings of 5: relit" || fail "two rings of 5: relit"

cat >s90.json <<'JSON'
{"scene": "population", "width": 50, "height": 50, "seed": 22,
 "rings": [{"theta_i": 45, "n": 90, "phi0": 2}], "distribution": "ggx",
 "population": {"tilt_max": 15}, "output": {"folder": "c90", "formats": ["exr"]}}
JSON
run_ok "synth, one ring of 90" "$SVBRDF" synth --quiet s90.json
run_ok "fit, one ring of 90" "$SVBRDF" fit c90/fit.json
grep "^fit:" err.txt | tail -1
"$TOOLS/mapstat" angle-pi c90/maps/phi_a.exr c90/truth/phi_a.exr --frac-within 0.05 0.99 &&
    pass "one ring of 90: phi_a" || fail "one ring of 90: phi_a"
"$TOOLS/mapstat" normal c90/maps/normal.exr c90/truth/normal.exr --frac-within 0.1 0.99 &&
    pass "one ring of 90: normal" || fail "one ring of 90: normal"
"$TOOLS/relight_check" c90/maps c90/truth --rings c90/fit.json --frac-within 1e-3 0.99 &&
    pass "one ring of 90: signal" || fail "one ring of 90: signal"
finish
