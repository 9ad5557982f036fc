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
finish
