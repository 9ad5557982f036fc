#!/bin/sh
# Lanes (docs/fit.md, "Lanes"): the estimate and LM kernels fit several
# pixels per work-item, one per lane of a float vector, each lane taking
# the next pixel of a shared queue when its own is done. A bug that let one
# lane read another's numbers, or a lane keep its last pixel's state, would
# make the maps depend on the lane count: here a two-ring capture fitted
# with 1 lane (the plain per-pixel code), 4 lanes and the device's default
# gives maps that agree within the tolerances of svbrdf compare; the run
# says how many pixels a work-item takes, by default the device's preferred
# float vector width as clinfo reads it; a lane count that is not offered
# is refused before any work.  Step budgets (docs/fit.md, "Loop limits":
# each launch of an LM kernel runs a few steps, saves its work-items'
# state, and the next launch goes on from it) give maps byte-identical to
# one launch, with the default lanes and with 1.  fit.precision "double"
# (docs/fit.md, "Precision": 4 pixels per work-item on a CPU, or 1) gives
# maps that agree with single precision, and its 1 and 4 lanes with each
# other, within the same tolerances; it is said in the summary, and with
# step budgets is byte-identical to one launch; 8 lanes are refused.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 48, "height": 40, "seed": 11,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
with_lanes() {   # N OUT: c/fit.json with fit.lanes N
    sed "s/\"fit\":[[:space:]]*{/\"fit\": {\"lanes\": $1, /" c/fit.json >"$2"
    grep -q "\"lanes\": $1" "$2" || fail "could not set fit.lanes in $2"
}
with_lanes 1 c/fit1.json
with_lanes 4 c/fit4.json
with_lanes 3 c/fit3.json

run_ok "fit, the device's lanes" "$SVBRDF" fit c/fit.json --out dflt
w=$(sed -n 's/.*, \([0-9]*\) pixels* per work-item.*/\1/p' err.txt)
[ -n "$w" ] && pass "the default run says $w pixel(s) per work-item" || fail "no 'per work-item' in the summary"
# ... and it is the device's preferred float vector width as clinfo reads
# it (1, 4, 8 or 16 below it): 16 on an AVX-512 CPU, no longer capped at 8
dev=$(sed -n "s/.* on '\([^']*\)' (.*/\1/p" err.txt | head -1)
pref=$(clinfo 2>/dev/null | awk -v d="$dev" '
    /Device Name/ { sub(/^[ \t]*Device Name[ \t]*/, ""); here = ($0 == d) }
    here && $1 == "float" && $3 == "/" { print $2; exit }')
if [ -n "$pref" ]; then
    want=1
    for k in 4 8 16; do [ "$pref" -ge $k ] && want=$k; done
    [ "$w" = "$want" ] && pass "$dev prefers $pref floats: $w lanes by default" ||
        fail "$dev prefers $pref floats (clinfo) but the fit took $w lanes (want $want)"
else
    echo "note: clinfo gave no float width for '$dev': the default's rule not checked"
fi
run_ok "fit, 1 lane" "$SVBRDF" fit c/fit1.json --out one
grep -q ", 1 pixel per work-item" err.txt && pass "fit.lanes 1 is used" || fail "fit.lanes 1 not reported"
run_ok "fit, 4 lanes" "$SVBRDF" fit c/fit4.json --out four
grep -q ", 4 pixels per work-item" err.txt && pass "fit.lanes 4 is used" || fail "fit.lanes 4 not reported"

for pair in "one dflt" "four dflt"; do
    set -- $pair
    run_ok "compare $1 with $2" "$SVBRDF" compare --maps "$1" "$2"
    grep -E "^compare: (alpha_x|ks|phi_a|normal|flags) " out.txt
    grep -q "the maps agree" out.txt && pass "$1 lane(s) against the default: the maps agree" ||
        fail "$1 lane(s) against the default: the maps differ"
done

sed 's/"fit":[[:space:]]*{/"fit": {"step_budget": 3, /' c/fit.json >c/fitb.json
sed 's/"fit":[[:space:]]*{/"fit": {"step_budget": 2, /' c/fit1.json >c/fit1b.json
grep -q '"step_budget": 3' c/fitb.json && grep -q '"step_budget": 2' c/fit1b.json ||
    fail "could not set fit.step_budget"
run_ok "fit, 3 steps a launch" "$SVBRDF" fit c/fitb.json --out budget
grep -q "run 3 steps a launch" err.txt && pass "the budget is used and said" || fail "no budget line: $(head -3 err.txt)"
same_maps dflt budget "3 steps a launch against one launch"
run_ok "fit, 1 lane, 2 steps a launch" "$SVBRDF" fit c/fit1b.json --out one_budget
same_maps one one_budget "1 lane, 2 steps a launch against one launch"

sed 's/"fit":[[:space:]]*{/"fit": {"precision": "double", /' c/fit.json >c/fitd.json
sed 's/"fit":[[:space:]]*{/"fit": {"precision": "double", "step_budget": 2, /' c/fit.json >c/fitdb.json
sed 's/"fit":[[:space:]]*{/"fit": {"precision": "double", "lanes": 1, /' c/fit.json >c/fitd1.json
sed 's/"fit":[[:space:]]*{/"fit": {"precision": "double", "lanes": 8, /' c/fit.json >c/fitd8.json
run_ok "fit in double" "$SVBRDF" fit c/fitd.json --out dbl
grep -Eq ", [14] pixels? per work-item, in double precision" err.txt && pass "double precision is used and said" ||
    fail "no double precision in the summary: $(grep per.work-item err.txt)"
run_ok "fit in double, 1 lane" "$SVBRDF" fit c/fitd1.json --out dbl1
grep -q ", 1 pixel per work-item, in double precision" err.txt && pass "double with fit.lanes 1 is used" ||
    fail "double with 1 lane not reported: $(grep per.work-item err.txt)"
run_ok "compare double's 1 lane with its default" "$SVBRDF" compare --maps dbl1 dbl
grep -q "the maps agree" out.txt && pass "double, 1 lane against the default: the maps agree" ||
    fail "double, 1 lane against the default: the maps differ"
run_ok "compare double with single" "$SVBRDF" compare --maps dbl dflt
grep -E "^compare: (alpha_x|ks|phi_a|normal|flags) " out.txt
grep -q "the maps agree" out.txt && pass "double against single: the maps agree" ||
    fail "double against single: the maps differ"
cmp -s dbl/alpha_x.exr one/alpha_x.exr && fail "double gave single's bytes: was it used?" ||
    pass "double's maps are not single's bytes"
run_ok "fit in double, 2 steps a launch" "$SVBRDF" fit c/fitdb.json --out dbl_budget
same_maps dbl dbl_budget "double, 2 steps a launch against one launch"
expect_error "double with 8 lanes" bad8 'fit.lanes: 8 with fit.precision "double"' "$SVBRDF" fit c/fitd8.json --out bad8

expect_error "a lane count not offered" bad "fit.lanes: 3 is not one of" "$SVBRDF" fit c/fit3.json --out bad
finish
