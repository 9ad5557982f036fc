#!/bin/sh
# svbrdf compare (issue 5): one capture fitted on two devices, the maps
# compared against documented tolerances (docs/compare.md).  PoCL with
# itself agrees exactly; PoCL and Mesa's rusticl (llvmpipe), two
# independent OpenCL implementations on this CPU, agree on the Fourier
# estimates of a one-ring capture for all but a few near-tied grid
# searches, and on the whole fit of a two-ring capture (one ring leaves
# ks and the roughnesses free, docs/fit.md, so there float rounding moves
# them along the free direction): at most 2% of any map's values outside
# (measured 1.3% and 1.0%).  llvmpipe ends a work-item's loops after
# 65535 iterations, so its LM kernels run in budgets of steps (docs/fit.md,
# "Loop limits"); it builds lm.cl's three kernels in some three minutes
# the first time.
# The rusticl part is skipped where rusticl is not installed.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 48, "height": 32, "seed": 9, "rings": [{"theta_i": 45, "n": 12}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "PoCL against itself" "$SVBRDF" compare c/fit.json --devices 0,0 --max-outside 0 --out self
grep "^compare:" out.txt | tail -3
grep -q "the maps agree" out.txt && pass "identical on one device" || fail "one device disagrees with itself"

# a difference must be found: those maps against a fit of another capture
sed 's/"seed": 9/"seed": 10/; s/"folder": "c"/"folder": "d"/' s.json >t.json
run_ok "synth another" "$SVBRDF" synth --quiet t.json
run_ok "fit it" "$SVBRDF" fit --quiet --out other d/fit.json
"$SVBRDF" compare --maps self/a other >cmp.txt 2>&1
rc=$?
[ $rc -eq 1 ] && grep -q "the maps differ" cmp.txt && pass "another capture's maps differ (exit 1)" ||
    { cat cmp.txt; fail "a difference was not found (exit $rc)"; }

if RUSTICL_ENABLE=llvmpipe "$SVBRDF" devices 2>/dev/null | grep -q llvmpipe; then
    RUSTICL_ENABLE=llvmpipe
    export RUSTICL_ENABLE
    run_ok "PoCL against rusticl (Fourier estimates)" "$SVBRDF" compare c/fit.json --devices pthread,llvmpipe \
        --estimate-only --max-outside 0.02 --out cross
    grep "^compare:" out.txt
    grep -q "the maps agree" out.txt && pass "PoCL and rusticl agree" || fail "PoCL and rusticl disagree"
    cat >r.json <<'JSON'
{"scene": "population", "width": 48, "height": 32, "seed": 11,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}], "distribution": "ggx",
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "output": {"folder": "r", "formats": ["exr"]}}
JSON
    # llvmpipe has no double: fit.precision "double" is refused before any work
    sed 's/"fit":[[:space:]]*{/"fit": {"precision": "double", /' c/fit.json >c/fitd.json
    expect_error "double on a device without it" nodbl "has no double precision (cl_khr_fp64)" \
        "$SVBRDF" fit c/fitd.json --device llvmpipe --out nodbl
    sed 's/"seed": 9,/"seed": 9, "precision": "double",/; s/"folder": "c"/"folder": "cd"/' s.json >sd.json
    expect_error "synth in double on a device without it" cd "has no double precision (cl_khr_fp64)" \
        "$SVBRDF" synth sd.json --device llvmpipe
    run_ok "synth two rings" "$SVBRDF" synth --quiet r.json
    run_ok "PoCL against rusticl (whole fit, two rings)" "$SVBRDF" compare r/fit.json \
        --devices pthread,llvmpipe --max-outside 0.02 --out cross2
    grep "loops after" err.txt | head -1
    grep "^compare:" out.txt
    grep -q "estimate_only" err.txt && fail "pixels left unfitted: $(grep -o 'estimate_only [0-9.]*%' err.txt)"
    grep -q "the maps agree" out.txt && pass "PoCL and rusticl agree on the whole fit" ||
        fail "PoCL and rusticl disagree on the whole fit"
    unset RUSTICL_ENABLE
else
    echo "rusticl (mesa-opencl-icd) not installed: cross-implementation part skipped"
fi
finish
