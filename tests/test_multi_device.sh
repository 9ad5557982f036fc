#!/bin/sh
# Several devices in one fit (issue 5): with --device A,B the devices share
# every band, chunk by chunk, each taking the next chunk when it is free.
# PoCL opened twice (two contexts on one device) gives outputs byte-identical
# to a single-device run, whatever the band height, and both take a share;
# PoCL and Mesa's rusticl together (Fourier estimates: test_compare.sh
# compares the whole fit, and llvmpipe's first build of lm.cl takes minutes,
# once is enough in make check) agree with PoCL alone within the
# tolerances of svbrdf compare (docs/compare.md), each taking a share (the
# rusticl part is skipped where rusticl is not installed); a device that is
# not there stops the run before any work, naming it.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 48, "height": 40, "seed": 4, "rings": [{"theta_i": 45, "n": 12}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit on one device" "$SVBRDF" fit --quiet c/fit.json --out one

share_ok() {   # DESCRIPTION: every device of the summary took some pixels
    line=$(grep "shared among" err.txt)
    if [ -n "$line" ] && ! echo "$line" | grep -q "' 0.0%"; then
        pass "$1: ${line#fit: }"
    else
        fail "$1: no share line, or a device took nothing: $line"
    fi
}
run_ok "fit on PoCL twice" "$SVBRDF" fit c/fit.json --out two --device 0,0
share_ok "PoCL twice"
same_maps one two "PoCL twice against PoCL once"
run_ok "fit on PoCL twice, 7-row bands" "$SVBRDF" fit c/fit.json --out two7 --device 0,0 --tile 7
share_ok "PoCL twice, 7-row bands"
same_maps one two7 "7-row bands shared against one device"

# Masked samples (codes at or above saturation_level 50000: a fifth of the
# pixels have one): a lane with a masked sample takes another path through
# the normal equations than its neighbours, and its result must not depend
# on which pixels share its vector (an earlier version did, on 0.1% of a
# two-ring capture's pixels).
sed 's/^{/{"saturation_level": 50000,/' c/fit.json >c/sat.json
run_ok "fit with masked samples" "$SVBRDF" fit c/sat.json --out sat1
grep -q "masked [1-9]" err.txt && pass "some pixels masked: $(grep -o 'masked [0-9.]*%' err.txt)" ||
    fail "no pixel masked: $(grep flagged err.txt)"
run_ok "fit with masked samples, shared, 7-row bands" "$SVBRDF" fit c/sat.json --out sat7 --device 0,0 --tile 7
same_maps sat1 sat7 "masked samples, 7-row bands shared against one device"

if RUSTICL_ENABLE=llvmpipe "$SVBRDF" devices 2>/dev/null | grep -q llvmpipe; then
    RUSTICL_ENABLE=llvmpipe
    export RUSTICL_ENABLE
    run_ok "estimates on PoCL" "$SVBRDF" fit --quiet --estimate-only c/fit.json --out est1 --device pthread
    # 8-row bands: 30 chunks of 64 pixels rather than 8 of 240, so that
    # llvmpipe, slower to start and to run, still finds some left (with
    # one band, PoCL at 16 lanes took all 8 chunks in a sanitizer build
    # before llvmpipe asked for its first)
    run_ok "estimates on PoCL and rusticl together" "$SVBRDF" fit --estimate-only c/fit.json --out est2 \
        --tile 8 --device pthread,llvmpipe
    share_ok "PoCL and rusticl"
    run_ok "compare them" "$SVBRDF" compare --maps est1 est2 --max-outside 0.02
    grep "^compare:" out.txt | tail -4
    grep -q "the maps agree" out.txt && pass "PoCL with rusticl agrees with PoCL alone" ||
        fail "PoCL with rusticl disagrees with PoCL alone"
    unset RUSTICL_ENABLE
else
    echo "rusticl (mesa-opencl-icd) not installed: the two-implementation part skipped"
fi

expect_error "a second device that is not there" bad "device 2 of 2" \
    "$SVBRDF" fit c/fit.json --out bad --device 0,99
sed 's/"seed": 4,/"seed": 4, "device": [0, 0],/' s.json >s2.json
expect_error "several devices for synth" bad2 "only a fit shares its work among devices" \
    "$SVBRDF" synth s2.json
finish
