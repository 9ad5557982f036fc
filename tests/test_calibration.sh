#!/bin/sh
# Calibration (issue 4): a synthetic capture (one brushed material, two
# rings, 0.5% noise) lit by an irradiance of (0.9, 0.75, 0.6), with a white
# patch of albedo 0.8 (a quarter of the image): fitted with
# calibration.white, the irradiance is measured within 1% and kd is
# absolute: its median error against the truth within 1% (measured 0.27%;
# 9% of the pixels, most of them on the patch, trade some kd for a rough
# lobe: a fit ambiguity of pure diffuse pixels, not the calibration's);
# with the irradiance given instead, the same; without
# calibration kd is off by the light's colour, and maps.json says so.
# A flash that fires unevenly (each image's light 0.92-1.07 times, drawn
# once): with calibration.white.per_image each image's light is measured
# on the patch (within 0.5% of the truth's, relative to their mean) and
# divided out, and the maps are as accurate as the issue asks of a
# two-ring capture; without it the same capture is fitted 10 times worse,
# and fit warns of the uneven light (not of a steady one).
# inspect and render --capture read the capture with the same light scales.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "uniform", "width": 40, "height": 30, "seed": 12,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "irradiance": [0.9, 0.75, 0.6],
 "white_patch": {"x": 20, "y": 15, "width": 20, "height": 15, "albedo": 0.8},
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
with() { # NAME JSON_KEYS
    sed "s/^{/{$2/; s/\"folder\":[[:space:]]*\"maps\"/\"folder\": \"$1\"/" c/fit.json >c/$1.json
}
with white '"calibration": {"white": {"x": 22, "y": 17, "width": 16, "height": 11, "albedo": 0.8}},'
with given '"calibration": {"irradiance": [0.9, 0.75, 0.6]},'
with none ''
run_ok "fit with the white patch" "$SVBRDF" fit c/white.json
grep "calibration" err.txt
set -- $(sed -n 's/.*calibration: irradiance \([0-9.e-]*\) \([0-9.e-]*\) \([0-9.e-]*\) .*/\1 \2 \3/p' err.txt)
awk -v r="${1:-0}" -v g="${2:-0}" -v b="${3:-0}" 'BEGIN {
    e = 0; d = r / 0.9 - 1; if (d < 0) d = -d; if (d > e) e = d
    d = g / 0.75 - 1; if (d < 0) d = -d; if (d > e) e = d
    d = b / 0.6 - 1; if (d < 0) d = -d; if (d > e) e = d
    printf "irradiance measured %s %s %s: worst relative error %.4f\n", r, g, b, e; exit !(e <= 0.01) }' &&
    pass "irradiance within 1%" || fail "irradiance within 1%"
"$TOOLS/mapstat" relative c/white/kd.exr c/truth/kd.exr --median-max 0.01 && pass "kd absolute: median within 1%" ||
    fail "kd absolute within 1%"
grep -q '"units":[[:space:]]*"absolute' c/white/maps.json && pass "maps.json says absolute" || fail "units"
run_ok "fit with the irradiance given" "$SVBRDF" fit c/given.json
"$TOOLS/mapstat" relative c/given/kd.exr c/truth/kd.exr --median-max 0.01 && pass "kd with the given irradiance" ||
    fail "kd with the given irradiance"
run_ok "fit without calibration" "$SVBRDF" fit c/none.json
"$TOOLS/mapstat" relative c/none/kd.exr c/truth/kd.exr --median-max 0.01 && fail "uncalibrated kd should be off" ||
    pass "uncalibrated kd is off by the light (image units)"
grep -q '"units":[[:space:]]*"image' c/none/maps.json && pass "maps.json says image units" || fail "units"
expect_error "a patch outside the images" c/bad "calibration.white: roi:" sh -c \
    "sed 's/^{/{\"calibration\": {\"white\": {\"x\": 35, \"y\": 0, \"width\": 10, \"height\": 10, \"albedo\": 0.8}},/; s/\"folder\":[[:space:]]*\"maps\"/\"folder\": \"bad\"/' c/fit.json >c/bad.json && \"$SVBRDF\" fit c/bad.json"

# per_image: a population of anisotropic lobes, two rings, 0.5% noise
cat >j.json <<'JSON'
{"scene": "population", "width": 80, "height": 40, "seed": 12,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "population": {"tilt_max": 10},
 "light_scale": [1.0197, 1.0387, 1.0472, 1.0708, 1.0384, 1.0676, 0.9246, 0.9945, 1.0709, 1.0238,
                 1.0641, 0.9381, 0.9951, 0.9595, 1.007, 1.0118, 0.9221, 0.9547, 0.9647, 1.0666],
 "white_patch": {"x": 48, "y": 0, "width": 32, "height": 36, "albedo": 0.8},
 "output": {"folder": "j", "formats": ["exr"]}}
JSON
run_ok "synth, the light uneven" "$SVBRDF" synth --quiet j.json
patch='"calibration": {"white": {"x": 49, "y": 1, "width": 30, "height": 34, "albedo": 0.8'
sed "s/^{/{$patch, \"per_image\": true}},/; s/\"folder\":[[:space:]]*\"maps\"/\"folder\": \"per\"/" j/fit.json >j/per.json
sed "s/^{/{$patch}},/; s/\"folder\":[[:space:]]*\"maps\"/\"folder\": \"whole\"/" j/fit.json >j/whole.json
run_ok "fit with per_image" "$SVBRDF" fit j/per.json
grep "each image's light" err.txt || fail "fit names the light scales it divided out"
res_per=$(median_residual)
light_scales j.json j/per/maps.json 0.005 && pass "light scales within 0.5% of the truth's" || fail "light scales"
spec() { "$TOOLS/mapstat" "$@" --where j/truth/ks.exr 1e-6 1e9; }   # the lobes, not the patch
spec relative j/per/alpha_x.exr j/truth/alpha_x.exr --median-max 0.01 --p95-max 0.05 &&
    spec relative j/per/alpha_y.exr j/truth/alpha_y.exr --median-max 0.01 --p95-max 0.05 &&
    spec relative j/per/ks.exr j/truth/ks.exr --median-max 0.02 &&
    spec relative j/per/kd.exr j/truth/kd.exr --median-max 0.03 &&
    spec angle-pi j/per/phi_a.exr j/truth/phi_a.exr --median-max 0.15 &&
    awk -v r="${res_per:-1}" 'BEGIN { printf "median relative residual %s\n", r; exit !(r <= 0.0075) }' &&
    pass "per_image: the two-ring accuracy, residual within 1.5x the noise" || fail "per_image accuracy"
run_ok "fit the same capture without per_image" "$SVBRDF" fit j/whole.json
grep "changes from image to image, from 0.91.* to 1.06.*per_image" err.txt &&
    pass "fit warns of the uneven light and names per_image" || fail "no warning of the uneven light"
awk -v r="$(median_residual)" 'BEGIN { printf "without per_image: median relative residual %s\n", r; exit !(r >= 0.015) }' &&
    pass "without per_image the residual is the light's unevenness (3x the noise)" || fail "residual without per_image"
spec relative j/whole/alpha_x.exr j/truth/alpha_x.exr --median-max 0.03
[ $? -eq 1 ] && pass "without per_image alpha_x is off (the light's unevenness fitted as reflectance)" ||
    fail "the uneven light should spoil alpha_x without per_image (median above 3%)"
grep -q '"light_scale"' j/whole/maps.json && fail "maps.json lists light scales not measured" ||
    pass "maps.json lists light scales only where measured"
run_ok "inspect with per_image" "$SVBRDF" inspect --json j/per.json
python3 - out.txt j/per/maps.json <<'PY' && pass "inspect reports the fit's light scales" || fail "inspect's light scales"
import json, sys
shown = [i["light_scale"] for i in json.load(open(sys.argv[1]))["inputs"]]
fit = json.load(open(sys.argv[2]))["model"]["light_scale"]
sys.exit(not (len(shown) == len(fit) and max(abs(a - b) for a, b in zip(shown, fit)) < 1e-9))
PY
# the same scene under a steady light: no warning
run_ok "synth, the light steady" "$SVBRDF" synth --quiet j.json --set output.folder=k \
    --set 'light_scale=[1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]'
sed "s/^{/{$patch}},/" k/fit.json >k/whole.json
run_ok "dry run of the steady capture" "$SVBRDF" fit --dry-run k/whole.json
grep "changes from image to image" err.txt && fail "a steady light warned of" ||
    pass "a steady light: no warning"
# render --capture reads the capture as fit does: each image's light divided out
run_ok "render --capture with per_image" "$SVBRDF" render j/per --capture j/per.json --out j/rendered
psnr=$(sed -n 's/.*images: PSNR \([0-9.]*\) dB overall.*/\1/p' out.txt)
awk -v p="${psnr:-0}" 'BEGIN { printf "re-rendered capture: PSNR %s dB overall\n", p; exit !(p >= 50) }' &&
    pass "render --capture divides each image's light out too (PSNR at least 50 dB; 37 dB with the light left in)" ||
    fail "render --capture with per_image"
expect_error "synth's light_scale of the wrong length" j/short "light_scale: expected an array of 20 numbers, one per image" \
    "$SVBRDF" synth --quiet j.json --set output.folder=j/short --set 'light_scale=[1, 1]'
expect_error "synth's light_scale not positive" j/neg "light_scale[3]: expected a number in (0, 10]" \
    "$SVBRDF" synth --quiet j.json --set output.folder=j/neg --set 'light_scale[3]=0'
expect_error "per_image not a boolean" j/bad "calibration.white.per_image: expected true or false" \
    "$SVBRDF" fit j/per.json --set calibration.white.per_image=1 --out j/bad
expect_error "per_image on a saturated patch" j/bad "calibration.white" \
    "$SVBRDF" fit j/per.json --set saturation_level=2000 --out j/bad
finish
