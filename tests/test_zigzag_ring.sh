#!/bin/sh
# One arm, two elevations: what leaves a one-ring capture's ks and
# roughnesses on a ridge (MODEL.md, "What one ring can and cannot tell") is
# that every light stands at one elevation, not that there is one ring. The
# same 20 photographs of one ring, its lights alternating 40 and 50 deg
# (rings[].elevations) instead of all at 45, fit to the bounds issue 3 asks
# of two rings (30 and 60 deg, 10 each): alpha_x and alpha_y median <= 1%,
# p95 <= 5%, ks median <= 2%, kd <= 3%, and relight under the issue's 48
# lights with a median <= 1%, its standard errors honest (the errors of
# alpha_x and of the relit signal within 2 sigma on 85-99%, issue 3's
# range). The ring at 45 deg misses them by far (its
# alpha_x and relit p95 at least 5 times the alternating ring's). GGX population, 1% noise,
# normals tilted up to 15 deg, 100 x 60. `fit` says, before any work, when
# every light stands at one elevation, and not otherwise. Two rings at one
# elevation (the 45 deg ring's lights as two rings of 10) are fitted as
# the one ring is: the one-ring rule is for the one elevation. The Fourier
# estimates alone (--estimate-only) flag ill_determined the pixels of one
# elevation, one ring or two, and none of two elevations.
. "$SRCDIR/tests/lib.sh"

python3 - <<'PY' || fail "write the scenes"
import json
base = {"scene": "population", "width": 100, "height": 60, "seed": 121,
        "noise": {"relative": 0.01}, "population": {"tilt_max": 15}}
def scene(name, ring):
    json.dump(dict(base, rings=[ring], output={"folder": name, "formats": ["exr"]}),
              open(name + ".json", "w"), indent=1)
scene("flat", {"n": 20, "theta_i": 45})
scene("zigzag", {"n": 20, "elevations": [40 if k % 2 == 0 else 50 for k in range(20)]})
# the flat ring's lights as two rings of 10 (one light on each of two arms)
json.dump(dict(base, rings=[{"n": 10, "theta_i": 45}, {"n": 10, "theta_i": 45, "phi0": 18}],
               output={"folder": "split", "formats": ["exr"]}), open("split.json", "w"), indent=1)
PY
for s in flat zigzag split; do
    run_ok "synth $s" "$SVBRDF" synth --quiet $s.json
done

run_ok "fit the ring at 45 deg" "$SVBRDF" fit flat/fit.json
grep "every light at 45.0 deg elevation" err.txt >/dev/null && pass "fit: one elevation said" ||
    fail "fit should say every light is at one elevation"
run_ok "fit the ring alternating 40 and 50 deg" "$SVBRDF" fit zigzag/fit.json
grep "every light at" err.txt >/dev/null && fail "fit said one elevation of the alternating ring" ||
    pass "fit: nothing said of two elevations"

spec() { "$TOOLS/mapstat" relative "$@" --where zigzag/truth/ks.exr 1e-6 1e9; }
spec zigzag/maps/alpha_x.exr zigzag/truth/alpha_x.exr --median-max 0.01 --p95-max 0.05 &&
    spec zigzag/maps/alpha_y.exr zigzag/truth/alpha_y.exr --median-max 0.01 --p95-max 0.05 &&
    spec zigzag/maps/ks.exr zigzag/truth/ks.exr --median-max 0.02 &&
    spec zigzag/maps/kd.exr zigzag/truth/kd.exr --median-max 0.03 &&
    "$TOOLS/mapstat" angle-pi zigzag/maps/phi_a.exr zigzag/truth/phi_a.exr --median-max 0.15 --p95-max 1 &&
    "$TOOLS/mapstat" normal zigzag/maps/normal.exr zigzag/truth/normal.exr --median-max 0.5 --p95-max 2 &&
    pass "one ring alternating 40 and 50 deg: the two-ring bounds" || fail "alternating ring: accuracy"
"$TOOLS/relight_check" zigzag/maps zigzag/truth --relight --median-max 0.01 --relight-sigma-within 0.85 0.99 &&
    pass "alternating ring relit under 48 new lights: median within 1%, sigma_relight honest" ||
    fail "alternating ring: relit"
"$TOOLS/mapstat" sigma zigzag/maps/alpha_x.exr zigzag/truth/alpha_x.exr --sigma zigzag/maps/sigma_alpha_x.exr \
    --coverage 2 0.85 0.99 && pass "alternating ring: alpha_x within 2 sigma on 85-99% of the pixels" ||
    fail "alternating ring: sigma_alpha_x"

# the ring at one elevation, for contrast: the ridge leaves alpha_x free,
# and its p95s are at least 5 times the alternating ring's (measured: 12
# times for alpha_x, 51% against 4.3%; 15 times relit, 121% against 8.2%).
# A ratio, not a fixed bound, so that a better one-ring rule keeps the
# contrast's meaning.
p95() { "$@" | sed -n 's/.* p95 \([^ ]*\) .*/\1/p' | head -1; }
ax_flat=$(p95 "$TOOLS/mapstat" relative flat/maps/alpha_x.exr flat/truth/alpha_x.exr --where flat/truth/ks.exr 1e-6 1e9)
ax_zig=$(p95 "$TOOLS/mapstat" relative zigzag/maps/alpha_x.exr zigzag/truth/alpha_x.exr --where zigzag/truth/ks.exr 1e-6 1e9)
re_flat=$(p95 "$TOOLS/relight_check" flat/maps flat/truth --relight)
re_zig=$(p95 "$TOOLS/relight_check" zigzag/maps zigzag/truth --relight)
echo "   p95 alpha_x: one elevation $ax_flat, alternating $ax_zig; relit: $re_flat, $re_zig"
awk -v a="$ax_flat" -v b="$ax_zig" 'BEGIN { exit !(b > 0 && a >= 5 * b) }' &&
    pass "at one elevation: alpha_x p95 at least 5 times the alternating ring's" ||
    fail "at one elevation alpha_x p95 $ax_flat, alternating $ax_zig: no contrast"
awk -v a="$re_flat" -v b="$re_zig" 'BEGIN { exit !(b > 0 && a >= 5 * b) }' &&
    pass "at one elevation: relit p95 at least 5 times the alternating ring's" ||
    fail "at one elevation relit p95 $re_flat, alternating $re_zig: no contrast"
# and the flag says which: most pixels of the one, next to none of the other
"$TOOLS/flagfrac" flat/maps/flags.exr 0 100 5 --min 0.3 &&
    "$TOOLS/flagfrac" zigzag/maps/flags.exr 0 100 5 --max 0.02 &&
    pass "ill_determined on the one elevation's pixels, not the two's" || fail "ill_determined"

# two rings at one elevation leave the same ridge as one ring, and the rule
# and its starts serve them alike: relit and alpha_x's p95 within a quarter
# of the one ring's (with the rule for one ring only, they were 4 and 1.3
# times the one ring's, the worst pixel relit 10,000 times wrong)
run_ok "fit two rings at 45 deg" "$SVBRDF" fit split/fit.json
grep "every light at 45.0 deg elevation: .* fixed by fit.one_ring_rule" err.txt >/dev/null &&
    pass "fit: two rings at one elevation said" || fail "fit should say the two rings stand at one elevation"
ax_two=$(p95 "$TOOLS/mapstat" relative split/maps/alpha_x.exr split/truth/alpha_x.exr --where split/truth/ks.exr 1e-6 1e9)
re_two=$(p95 "$TOOLS/relight_check" split/maps split/truth --relight)
awk -v a="${ax_flat:-0}" -v b="${ax_two:-1e9}" -v c="${re_flat:-0}" -v d="${re_two:-1e9}" 'BEGIN {
    printf "p95 alpha_x: one ring %s, two at one elevation %s; relit: %s, %s\n", a, b, c, d
    exit !(a > 0 && c > 0 && b <= 1.25 * a && d <= 1.25 * c) }' &&
    pass "two rings at one elevation: fitted as one ring is" || fail "two rings at one elevation"
"$TOOLS/flagfrac" split/maps/flags.exr 0 100 5 --min 0.3 && pass "two rings at one elevation: ill_determined" ||
    fail "two rings at one elevation: ill_determined"
# the Fourier estimates alone (--estimate-only) mark every pixel of one
# elevation ill_determined, one ring or two, and none of two elevations
for s in flat split zigzag; do
    run_ok "estimates of $s" "$SVBRDF" fit $s/fit.json --estimate-only --set output.folder=est
done
"$TOOLS/flagfrac" flat/est/flags.exr 0 100 5 --min 1 && "$TOOLS/flagfrac" split/est/flags.exr 0 100 5 --min 1 &&
    "$TOOLS/flagfrac" zigzag/est/flags.exr 0 100 5 --max 0 &&
    pass "estimates: ill_determined at one elevation only" || fail "estimates' ill_determined"
finish
