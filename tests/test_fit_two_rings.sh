#!/bin/sh
# The full fit on a two-ring capture (theta_i 30 and 60 deg, N = 10 each),
# GGX, 1% noise, tilt up to 15 deg (issue 3):
#   alpha_x, alpha_y: median relative error <= 1%, p95 <= 5%;
#   ks median <= 2%, kd median <= 3%;
#   honest standard errors: 85% to 99% of pixels have |alpha_x error| <= 2 sigma;
#   the same range for ks and kd, channel by channel (sigma_ks, sigma_kd);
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
for q in ks kd; do
    for ch in R G B; do
        "$TOOLS/mapstat" sigma c/maps/$q.exr c/truth/$q.exr --sigma c/maps/sigma_$q.exr --channel $ch \
            --coverage 2 0.85 0.99 && pass "sigma($q) $ch is honest" || fail "sigma($q) $ch"
    done
done
"$TOOLS/relight_check" c/maps c/truth --relight --median-max 0.01 --p95-max 0.05 &&
    pass "relighting" || fail "relighting"
# reported (docs/fit.md): how the relight_uncertain flag and sigma_relight
# do where the capture determines everything
"$TOOLS/relight_check" c/maps c/truth --relight --relight-flag-coverage 0.1 0 --relight-sigma-within 0 1 | tail -2

# noise_free NAME RINGS SIZE: a noise-free GGX population capture of those
# rings into NAME, fitted; phi_a within 0.05 deg, the normal within 0.1 deg
# and the capture's signal within 1e-3 on 99% of the pixels
noise_free() {
    cat >$1.json <<JSON
{"scene": "population", "width": $3, "height": $3, "seed": 22, "rings": $2, "distribution": "ggx",
 "population": {"tilt_max": 15}, "output": {"folder": "$1", "formats": ["exr"]}}
JSON
    run_ok "synth $1" "$SVBRDF" synth --quiet $1.json
    run_ok "fit $1" "$SVBRDF" fit $1/fit.json
    grep "^fit:" err.txt | tail -1
    "$TOOLS/mapstat" angle-pi $1/maps/phi_a.exr $1/truth/phi_a.exr --frac-within 0.05 0.99 &&
        pass "$1: phi_a" || fail "$1: phi_a"
    "$TOOLS/mapstat" normal $1/maps/normal.exr $1/truth/normal.exr --frac-within 0.1 0.99 &&
        pass "$1: normal" || fail "$1: normal"
    "$TOOLS/relight_check" $1/maps $1/truth --rings $1/fit.json --frac-within 1e-3 0.99 &&
        pass "$1: signal" || fail "$1: signal"
}

noise_free c5 '[{"theta_i": 30, "n": 5}, {"theta_i": 60, "n": 5, "phi0": 15}]' 100
"$TOOLS/mapstat" relative c5/maps/alpha_x.exr c5/truth/alpha_x.exr --frac-within 0.01 0.99 &&
    pass "c5: alpha_x" || fail "c5: alpha_x"
"$TOOLS/relight_check" c5/maps c5/truth --relight --frac-within 0.01 0.99 &&
    pass "c5: relit" || fail "c5: relit"
noise_free c90 '[{"theta_i": 45, "n": 90, "phi0": 2}]' 50
finish
