#!/bin/sh
# Lights near the sample (light_distance; docs/model.md, "A near light"):
# svbrdf synth renders each pixel under each light from the pixel's own
# direction, with the light's inverse square; fit with the same
# light_distance (synth writes it into fit.json) divides the inverse
# square out and fits the full model at each pixel's own directions.
# Two rings, lights 3 image widths from the centre, 0.5% noise: the
# two-ring accuracy, the residual the noise's; the same capture fitted as
# if the lights were distant: the normal degrees off and the residual four
# times the noise. The pixels' places are the images' whatever the bands,
# the devices' chunks (which start within rows) or a region of interest:
# the same maps bit for bit (and in launches that go on from a saved
# state, as on llvmpipe), and a corner re-rendered through its own
# directions. One ring at 4 widths, 1% noise: phi_a and the normal at
# issue 3's one-ring bounds (distant: the normal 5 degrees off). svbrdf
# report's fit at each sample is at that sample's own direction; inspect
# names the distance. The rig's axis off the images' centre
# (light_centre): fitted around it, the two-ring accuracy; around the
# images' centre, the normal degrees off.
# Refusals: a light over the sample, an axis outside the images or not a
# pair of numbers; light_centre with distant lights is warned of.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 64, "height": 48, "seed": 14,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "population": {"tilt_max": 10},
 "light_distance": 3,
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth, the lights 3 widths away" "$SVBRDF" synth --quiet s.json
grep -q '"light_distance":[[:space:]]*3' c/fit.json && pass "synth names light_distance in fit.json" ||
    fail "fit.json without light_distance"
run_ok "fit, the lights near" "$SVBRDF" fit c/fit.json
grep -q "lights 3 image widths from the images' centre (light_distance)" err.txt &&
    pass "fit says it sees the lights near" || fail "fit's line on the near lights"
two_ring_accuracy c/maps c/truth 0.0075 &&
    pass "near lights: the two-ring accuracy, the residual within 1.5x the noise" || fail "near lights' accuracy"

run_ok "the estimates alone" "$SVBRDF" fit c/fit.json --estimate-only --out c/est
grep -q "(the Fourier estimates, all --estimate-only writes, take the rings' directions)" err.txt &&
    pass "--estimate-only says its estimates take the rings' directions" || fail "--estimate-only's line on near lights"
run_ok "inspect --json" "$SVBRDF" inspect --json c/fit.json
python3 -c "import json, sys; j = json.load(open('out.txt')); sys.exit(j.get('light_distance') != 3 or j.get('light_centre') != [32, 24])" &&
    pass "inspect --json names light_distance, and light_centre the images' centre" ||
    fail "inspect --json without light_distance or light_centre"
run_ok "inspect" "$SVBRDF" inspect c/fit.json
grep -q "lights 3 image widths from the images' centre (light_distance); the means below are of the images as stored" out.txt &&
    pass "inspect says the means are the images' as stored" || fail "inspect's line on the near lights"

taken_for_distant c/fit.json c light_distance=0 "the lights"

# each pixel's place: 7-row bands, and two devices sharing each band in
# chunks that start within rows
# (a step budget: each lane's place is saved with the rest of it)
pieces_hold c/fit.json c "near lights"
run_ok "fit on PoCL twice, 7-row bands" "$SVBRDF" fit --quiet c/fit.json --device 0,0 --tile 7 --out c/two
same_maps c/maps c/two "near lights, two devices' chunks against one device"
corner_rendered c/fit.json c light_distance=0 "its own light directions"

# one ring (the paper's rig), 4 widths away
cat >one.json <<'JSON'
{"scene": "population", "width": 64, "height": 48, "seed": 31,
 "rings": [{"theta_i": 45, "n": 20, "phi0": 5}],
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "light_distance": 4,
 "output": {"folder": "one", "formats": ["exr"]}}
JSON
one_ring_near one.json one light_distance=0 "the lights 4 widths away"

# the report's fit at each sample: noise-free, a pixel at each corner,
# where the directions differ most from the ring's, the rig's axis off the
# images' centre
cat >r.json <<'JSON'
{"scene": "population", "width": 24, "height": 16, "seed": 5,
 "rings": [{"theta_i": 30, "n": 8}, {"theta_i": 60, "n": 8, "phi0": 20}],
 "population": {"tilt_max": 10}, "light_distance": 2, "light_centre": [9, 10],
 "output": {"folder": "r", "formats": ["exr"]}}
JSON
run_ok "synth, noise-free, 2 widths away" "$SVBRDF" synth --quiet r.json
run_ok "fit it" "$SVBRDF" fit --quiet r/fit.json
run_ok "report four corners" "$SVBRDF" report r/maps --capture r/fit.json --pixel 0,0 --pixel 23,0 --pixel 0,15 \
    --pixel 23,15 --out r/report
# (masked samples, saturated where the corners are nearer the lights, left out)
python3 "$SRCDIR/tests/report_fits.py" r/report/report.html | awk '{
    printf "4 corner pixels: the fit at each sample'\''s own light within %.3g%% of it (need 1%%); the curve at the ring'\''s directions up to %.3g%% off\n", 100 * $1, 100 * $2
    exit !($1 <= 0.01 && $2 > 0.02) }' >chk.txt && pass "$(cat chk.txt)" || { fail "the report's fit at near lights"; cat chk.txt; }

expect_error "a light over the sample" c/bad "light_distance: 0.5 image widths puts the lights over the sample" \
    "$SVBRDF" fit c/fit.json --set light_distance=0.5 --out c/bad

# the rig's axis off the images' centre: light_centre, pixels, x right and
# y down from the images' top-left corner (synth writes it into fit.json)
sed -e 's/"light_distance": 3,/"light_distance": 3, "light_centre": [18, 34.5],/' -e 's/"folder": "c"/"folder": "ax"/' s.json >ax.json
run_ok "synth, the rig's axis at (18, 34.5)" "$SVBRDF" synth --quiet ax.json
python3 -c "import json, sys; sys.exit(json.load(open('ax/fit.json')).get('light_centre') != [18, 34.5])" &&
    pass "synth names light_centre in fit.json" || fail "fit.json without light_centre"
run_ok "fit around the axis" "$SVBRDF" fit ax/fit.json
grep -q "lights 3 image widths from the rig's axis at (18, 34.5) (light_distance, light_centre)" err.txt &&
    pass "fit names the axis" || fail "fit's line on the axis"
two_ring_accuracy ax/maps ax/truth 0.0075 &&
    pass "around light_centre: the two-ring accuracy, the residual within 1.5x the noise" || fail "light_centre's accuracy"
run_ok "fit around the images' centre" "$SVBRDF" fit --quiet ax/fit.json --set light_centre=null --out ax/mid
"$TOOLS/mapstat" normal ax/mid/normal.exr ax/truth/normal.exr --median-max 1
[ $? -eq 1 ] && pass "the axis taken at the images' centre: the normal off (median above 1 degree)" ||
    fail "the axis taken at the images' centre should tilt the normal"
psnr=$(render_psnr ax/maps ax/fit.json ax/r)
mid=$(render_psnr ax/maps ax/fit.json ax/r2 --set light_centre=null)
awk -v p="${psnr:-0}" -v f="${mid:-99}" 'BEGIN { printf "re-rendered: PSNR %s dB around the axis, %s dB around the images'\'' centre\n", p, f
    exit !(p >= 50 && f < p - 6) }' &&
    pass "render --capture around light_centre" || fail "render --capture's axis"
run_ok "fit as if distant, light_centre left in" "$SVBRDF" fit --quiet ax/fit.json --set light_distance=0 --out ax/far
grep -q "warning: light_centre: not used: the lights are distant (light_distance 0)" err.txt &&
    pass "light_centre with distant lights: warned of" || fail "no warning for light_centre with distant lights"
expect_error "an axis outside the images" ax/bad "light_centre: (70, 10) lies outside the 64 x 48 images" \
    "$SVBRDF" fit ax/fit.json --set 'light_centre=[70, 10]' --out ax/bad
expect_error "an axis that is not a pair" ax/bad "light_centre: expected [x, y], the rig's axis in pixels" \
    "$SVBRDF" fit ax/fit.json --set 'light_centre=[18]' --out ax/bad
expect_error "synth: an axis outside the images" ax/bad "light_centre: (18, -1) lies outside the 64 x 48 images" \
    "$SVBRDF" synth ax.json --set 'light_centre=[18, -1]' --out ax/bad
finish
