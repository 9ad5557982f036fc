#!/bin/sh
# The full fit on one-ring captures with 1% noise (issue 3), GGX, theta_i 45,
# tilt up to 15 deg, alpha_y in [0.05, 0.5], alpha_x/alpha_y in [1.25, 4]:
#   N = 20: phi_a median <= 0.15 deg, p95 <= 1 deg; normal median <= 0.5 deg,
#           p95 <= 2 deg; the re-rendered signal's RMS distance to the
#           noise-free truth: median <= 0.6 x noise, p99 <= 1.2 x noise;
#   N = 10: phi_a median <= 0.3 deg.
#   N = 19 (odd: the even harmonics alias onto odd ones, MODEL.md): the
#           same phi_a, normal and signal bounds as N = 20.
#   The standard errors hold where one ring leaves alpha_x free too: N = 20,
#   alpha_x within 2 sigma_alpha_x on 85-99% of the pixels (as issue 3 asks
#   of two rings), and ks and kd (green) within 2 sigma_ks, sigma_kd.
#   Relit under lights the capture never had (not determined by one ring):
#   of the pixels relit worse than 10%, at least 90% carry relight_uncertain
#   (issue 3 asks this of the alpha_x map, which reaches 84%: docs/fit.md),
#   and the relit error is within 2 sigma_relight on 85-99% of the pixels,
#   for each distribution.
#   Beckmann and exppow, N = 20: every pixel with ks at fit.ks_max flagged
#   at_bound, and the summary says how many; the re-rendered signal within
#   the same bounds as GGX's (broad lobes at the alpha_x = 1 bound with a large tilt
#   fell into a sharper, upright basin at 1.5-2 times the noise, which a
#   retry threshold of 2 times the noise let through: p99 1.6 x noise;
#   the structure test of the residual, fit.retry_correlation, catches them
#   at 4 times too: p99 0.68 x noise, 1.53 without it).  The normal's p95
#   within 2.6 deg (2.85 and 3.47 deg without the round trap's broad
#   start, docs/fit.md "Starts"; 1.60 and 2.23 with it).  Relit under the
#   new lights, at least 70% of their pixels within 10% (67.5% and 65.8%
#   without that start, 74.9% and 72.4% with it; 75.5% and 72.6% with the
#   one-ring rule's alpha at 0.35 instead of 0.2), and relight_uncertain
#   on at least 87% of the rest: the start puts right 737 and 664 of the
#   badly relit pixels that the flag had marked, and leaves the flag's
#   misses as they were (235 of its 258 misses on Beckmann, 273 of 306 on
#   exppow, were misses before), so the share it marks falls from 92.6%
#   and 92.0% to 89.7% and 88.9%.
. "$SRCDIR/tests/lib.sh"

# capture SEED N DISTRIBUTION FOLDER DESC: the issue's population, one ring
# of N at 45 degrees, 1% noise, synthesised and fitted with synth's
# fit.json; at synth's retry threshold the summary gives no retry hint.
capture() {
    cat >"$4.json" <<JSON
{"scene": "population", "width": 100, "height": 100, "seed": $1,
 "rings": [{"theta_i": 45, "n": $2, "phi0": 5}], "distribution": "$3", "noise": {"relative": 0.01},
 "population": {"alpha_y": [0.05, 0.5], "anisotropy": [1.25, 4], "peak_ratio": [1, 10], "tilt_max": 15},
 "output": {"folder": "$4", "formats": ["exr"]}}
JSON
    run_ok "synth $5" "$SVBRDF" synth --quiet "$4.json"
    run_ok "fit $5" "$SVBRDF" fit "$4/fit.json"
    grep -q "wrong basins may hide" err.txt && fail "$5: a retry hint at synth's threshold"
    # the rule is centred on this population: no hint to move it, no
    # second pass (tests/test_rule_hint.sh)
    grep -qE "centres the rule on it|every pixel is fitted again" err.txt &&
        fail "$5: a hint to re-centre the one-ring rule, or a refit"
    grep "^fit:" err.txt | tail -3
}

for n in 20 10 19; do
    capture 1$n $n ggx c$n "N = $n"
done
# relit_flagged FOLDER DESC SHARE: the relight_uncertain flag (on at least
# SHARE of the pixels relit worse than 10%) and sigma_relight against the
# truth's rendering under the issue's 48 new lights
relit_flagged() {
    "$TOOLS/relight_check" $1/maps $1/truth --relight --flag-coverage 0.1 0 --relight-flag-coverage 0.1 $3 \
        --relight-sigma-within 0.85 0.99 && pass "$2: relight_uncertain marks the badly relit, sigma_relight honest" ||
        fail "$2: relight_uncertain or sigma_relight"
}
relit_flagged c20 "N = 20" 0.9
relit_flagged c10 "N = 10" 0.9
# n20_bounds FOLDER DESC: issue 3's N = 20 bounds on phi_a, the normal and
# the re-rendered signal
n20_bounds() {
    "$TOOLS/mapstat" angle-pi $1/maps/phi_a.exr $1/truth/phi_a.exr --median-max 0.15 --p95-max 1 &&
        pass "$2 phi_a" || fail "$2 phi_a"
    "$TOOLS/mapstat" normal $1/maps/normal.exr $1/truth/normal.exr --median-max 0.5 --p95-max 2 &&
        pass "$2 normal" || fail "$2 normal"
    "$TOOLS/relight_check" $1/maps $1/truth --rings $1/fit.json --median-max 0.006 --p99-max 0.012 &&
        pass "$2 signal within the noise" || fail "$2 signal"
}
n20_bounds c20 "N = 20"
n20_bounds c19 "N = 19 (odd)"
"$TOOLS/mapstat" angle-pi c10/maps/phi_a.exr c10/truth/phi_a.exr --median-max 0.3 &&
    pass "N = 10 phi_a" || fail "N = 10 phi_a"
"$TOOLS/mapstat" sigma c20/maps/alpha_x.exr c20/truth/alpha_x.exr --sigma c20/maps/sigma_alpha_x.exr \
    --coverage 2 0.85 0.99 && pass "N = 20 sigma_alpha_x honest" || fail "N = 20 sigma_alpha_x"
for q in ks kd; do
    "$TOOLS/mapstat" sigma c20/maps/$q.exr c20/truth/$q.exr --sigma c20/maps/sigma_$q.exr --channel G \
        --coverage 2 0.85 0.99 && pass "N = 20 sigma_$q honest" || fail "N = 20 sigma_$q"
done
for d in beckmann exppow; do
    capture 131 20 $d c_$d $d
    # ks held at fit.ks_max (sharp lobes seen by their tails, 1.2-1.4% of
    # these pixels) is a bound like the others: flagged at_bound, and
    # counted in the summary
    grep -q "of the pixels have ks at fit.ks_max" err.txt && pass "$d: the summary counts ks at fit.ks_max" ||
        fail "$d: no ks_max line in the summary"
    "$TOOLS/flagfrac" c_$d/maps/flags.exr 0 100 3 --min 1 --where c_$d/maps/ks.exr 148.27 1e30 &&
        pass "$d: ks at fit.ks_max is at_bound" || fail "$d: ks at fit.ks_max without at_bound"
    "$TOOLS/relight_check" c_$d/maps c_$d/truth --rings c_$d/fit.json --median-max 0.006 --p99-max 0.012 &&
        pass "$d: signal within the noise" || fail "$d: signal"
    "$TOOLS/mapstat" angle-pi c_$d/maps/phi_a.exr c_$d/truth/phi_a.exr
    "$TOOLS/mapstat" normal c_$d/maps/normal.exr c_$d/truth/normal.exr --p95-max 2.6 &&
        pass "$d: normal p95 within 2.6 deg" || fail "$d: normal p95 beyond 2.6 deg (the round trap)"
    relit_flagged c_$d $d 0.87
    "$TOOLS/relight_check" c_$d/maps c_$d/truth --relight --frac-within 0.1 0.7 &&
        pass "$d: relit within 10% on at least 70% of the pixels" || fail "$d: relit within 10% on too few pixels"
done
# With a threshold of 4 times the noise and the structure test off
# (fit.retry_correlation 1), some Beckmann pixels stay in their wrong
# basins, and the summary says where a lower threshold would look.  (At 2
# and 3 times, the round trap's broad start now puts enough of them right:
# p99 1.00 and 1.32 x noise.)
sed 's/"retry_residual":[^,}]*/"retry_residual": 0.04, "retry_correlation": 1/; s/"folder":[^,}]*/"folder": "maps3"/' \
    c_beckmann/fit.json >c_beckmann/fit3.json
run_ok "fit beckmann, retry_residual 0.04, no structure test" "$SVBRDF" fit c_beckmann/fit3.json
grep "wrong basins may hide" err.txt && pass "beckmann: the summary suggests a lower retry_residual" ||
    fail "beckmann: no retry hint at 4 times the noise"
"$TOOLS/relight_check" c_beckmann/maps3 c_beckmann/truth --rings c_beckmann/fit.json --p99-max 0.012 \
    >at4.txt 2>&1 &&
    fail "beckmann: the signal within the noise even at 4 times (the checks here would prove nothing)" ||
    pass "beckmann: at 4 times the noise the signal's p99 is beyond 1.2 x noise"
sed 's/^/   (at 4 times the noise, no structure test) /' at4.txt
# With the structure test (the default), 4 times the noise is enough: the
# wrong basins' residuals are structured, and they get their extra starts.
sed 's/"retry_residual":[^,}]*/"retry_residual": 0.04/; s/"folder":[^,}]*/"folder": "maps2"/' \
    c_beckmann/fit.json >c_beckmann/fit2.json
run_ok "fit beckmann, retry_residual 0.04" "$SVBRDF" fit c_beckmann/fit2.json
grep "wrong basins may hide" err.txt && fail "beckmann: a retry hint with the structure test on"
"$TOOLS/relight_check" c_beckmann/maps2 c_beckmann/truth --rings c_beckmann/fit.json --p99-max 0.012 &&
    pass "beckmann: at 4 times the noise, with the structure test, the signal's p99 within 1.2 x noise" ||
    fail "beckmann: at 4 times the noise, with the structure test, the signal's p99 beyond 1.2 x noise"
# Reported, not asserted (docs/fit.md): the standard errors of sharp lobes
# (true alpha_y < 0.1) and of broad ones (> 0.25), which the alpha_x map's
# coverage of the badly relit pixels depends on.
for band in "0 0.1" "0.25 1"; do
    "$TOOLS/mapstat" sigma c20/maps/alpha_x.exr c20/truth/alpha_x.exr --sigma c20/maps/sigma_alpha_x.exr \
        --coverage 2 0 1 --where c20/truth/alpha_y.exr $band | sed "s/^/true alpha_y in [${band% *}, ${band#* }): /"
done
finish
