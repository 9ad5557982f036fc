#!/bin/sh
# A camera near the sample (camera_distance; docs/model.md, "A near
# camera"): svbrdf synth renders each pixel as the camera sees it, from its
# own view, and fit with the same camera_distance (synth writes it into
# fit.json) fits the full model at each pixel's own view. Two rings, the
# camera 1.5 image widths over the images' centre (a 50 mm lens on a full
# frame), 0.5% noise: the two-ring accuracy, the residual the noise's; the
# same capture fitted as if the camera were distant: the normal degrees off
# and the residual three times the noise. The pixels' places hold whatever
# the bands or the launches (a step budget): the same maps bit for bit; a
# corner re-rendered at its own views. One ring at 2 widths, 1% noise:
# phi_a and the normal at issue 3's one-ring bounds. A near lamp around an
# axis off the centre and the near camera together: the two-ring accuracy.
# svbrdf report's fit at each sample is at the pixel's own view; inspect
# names the distance. Refusals: a camera nearer than half a width.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 64, "height": 48, "seed": 14,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "population": {"tilt_max": 10},
 "camera_distance": 1.5,
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth, the camera 1.5 widths over the sample" "$SVBRDF" synth --quiet s.json
python3 -c "import json, sys; sys.exit(json.load(open('c/fit.json')).get('camera_distance') != 1.5)" &&
    pass "synth names camera_distance in fit.json" || fail "fit.json without camera_distance"
run_ok "fit, the camera near" "$SVBRDF" fit c/fit.json
grep -q "the camera 1.5 image widths over the images' centre (camera_distance): the full fit sees each pixel from its own view" err.txt &&
    pass "fit says it sees each pixel from its own view" || fail "fit's line on the camera"
two_ring_accuracy c/maps c/truth 0.0075 &&
    pass "near camera: the two-ring accuracy, the residual within 1.5x the noise" || fail "near camera's accuracy"
run_ok "the estimates alone" "$SVBRDF" fit c/fit.json --estimate-only --out c/est
grep -q "(the Fourier estimates, all --estimate-only writes, take the view +z)" err.txt &&
    pass "--estimate-only says its estimates take the view +z" || fail "--estimate-only's line on the camera"
run_ok "inspect --json" "$SVBRDF" inspect --json c/fit.json
python3 -c "import json, sys; sys.exit(json.load(open('out.txt')).get('camera_distance') != 1.5)" &&
    pass "inspect --json names camera_distance" || fail "inspect --json without camera_distance"

taken_for_distant c/fit.json c camera_distance=0 "the camera"

# each pixel's place: 7-row bands, and launches that go on from a saved state
pieces_hold c/fit.json c "near camera"
corner_rendered c/fit.json c camera_distance=0 "its own views"

# one ring (the paper's rig), the camera 2 widths over it
cat >one.json <<'JSON'
{"scene": "population", "width": 64, "height": 48, "seed": 31,
 "rings": [{"theta_i": 45, "n": 20, "phi0": 5}],
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "camera_distance": 2,
 "output": {"folder": "one", "formats": ["exr"]}}
JSON
one_ring_near one.json one camera_distance=0 "the camera 2 widths over it"

# the lamp near too, around an axis off the images' centre
sed -e 's/"camera_distance": 1.5,/"camera_distance": 1.5, "light_distance": 3, "light_centre": [22, 30],/' \
    -e 's/"folder": "c"/"folder": "both"/' s.json >both.json
run_ok "synth, the lamp and the camera near" "$SVBRDF" synth --quiet both.json
run_ok "fit them" "$SVBRDF" fit both/fit.json
two_ring_accuracy both/maps both/truth 0.0075 &&
    pass "the lamp and the camera near: the two-ring accuracy" || fail "the lamp and the camera near"

# the report's fit at each sample: noise-free, a pixel at each corner,
# where the views differ most from +z
cat >r.json <<'JSON'
{"scene": "population", "width": 24, "height": 16, "seed": 5,
 "rings": [{"theta_i": 30, "n": 8}, {"theta_i": 60, "n": 8, "phi0": 20}],
 "population": {"tilt_max": 10}, "camera_distance": 1,
 "output": {"folder": "r", "formats": ["exr"]}}
JSON
run_ok "synth, noise-free, the camera 1 width over it" "$SVBRDF" synth --quiet r.json
run_ok "fit it" "$SVBRDF" fit --quiet r/fit.json
report_fit() { # OUT [--set ...]: the worst fit at a sample of the four corners, over the ring's brightest
    out=$1
    shift
    "$SVBRDF" report r/maps --capture r/fit.json "$@" --pixel 0,0 --pixel 23,0 --pixel 0,15 --pixel 23,15 \
        --out "$out" >/dev/null 2>&1 || { echo 9; return; }
    python3 "$SRCDIR/tests/report_fits.py" "$out/report.html" | cut -d' ' -f1
}
own=$(report_fit r/report)
plain=$(report_fit r/report-far --set camera_distance=0)
awk -v a="$own" -v b="$plain" 'BEGIN { printf "4 corner pixels: the fit at each sample within %.3g%% of it at their own views, %.3g%% at +z\n", 100 * a, 100 * b
    exit !(a <= 0.01 && b > 0.02) }' && pass "the report's fit at each pixel's own view" || fail "the report's views"

expect_error "a camera over the sample" c/bad "camera_distance: 0.3 image widths sees the images over more than 90 degrees" \
    "$SVBRDF" fit c/fit.json --set camera_distance=0.3 --out c/bad
finish
