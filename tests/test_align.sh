#!/bin/sh
# Alignment (issue 4): a synthetic capture (the `texture` scene: smooth
# colours and a fine grain, broad anisotropic highlights that move with the
# light) whose images are shifted (up to 8 px) and turned (up to 1 deg) by
# known warps is registered by `svbrdf align` within 0.05 px RMS at the
# image corners, and the maps fitted after alignment match those of the
# same capture unshifted: phi_a median difference <= 0.2 deg away from
# the edges (a 12-pixel margin left out by the region of interest). A
# transparent cut-out holding a static pattern is left out of the
# registration (within 0.05 px RMS still).
# Lamps 3 image widths away (light_distance; two rings): the images are
# registered with the light made even (the lamps' slope across them made
# ECC fail to converge, before session 31), and the light is divided out at
# the sample's point that each aligned sample shows, not at the moved
# camera's pixel: the maps match the unshifted capture's, normal median
# <= 0.1 deg (0.22 deg divided before the warp).  With the lamps' flat
# field alone (cards, no light_distance) `svbrdf align` registers them too.
# render --capture of the aligned maps reads the images through the fit's
# warps (above 60 dB; unaligned, 18.5 dB).
. "$SRCDIR/tests/lib.sh"

for kind in shifted still; do
    misalign=
    [ $kind = shifted ] && misalign='"misalign": {"shift_max": 8, "angle_max": 1},'
    cat >$kind.json <<JSON
{"scene": "texture", "width": 160, "height": 120, "seed": 3, "rings": [{"theta_i": 45, "n": 10}],
 $misalign "output": {"folder": "$kind", "formats": ["exr"]}}
JSON
    run_ok "synth $kind" "$SVBRDF" synth --quiet $kind.json
done
run_ok "align" "$SVBRDF" align shifted/fit.json
grep "align:" err.txt | head -4
python3 "$SRCDIR/tests/warp_check.py" shifted/maps/warps.json shifted/truth/warps.json 160 120 0.05 &&
    pass "registered within 0.05 px RMS at the corners" || fail "registration"

crop='"roi": {"x": 12, "y": 12, "width": 136, "height": 96},'
sed "s/^{/{$crop \"align\": {\"model\": \"euclidean\"},/" shifted/fit.json >shifted/aligned.json
sed "s/^{/{$crop/" still/fit.json >still/crop.json
run_ok "fit the shifted capture, aligned" "$SVBRDF" fit shifted/aligned.json
[ -f shifted/maps/warps.json ] && pass "the fit writes its warps" || fail "no warps.json beside the maps"
run_ok "fit the unshifted capture" "$SVBRDF" fit still/crop.json
"$TOOLS/mapstat" angle-pi shifted/maps/phi_a.exr still/maps/phi_a.exr --median-max 0.2 &&
    pass "phi_a after alignment matches the unshifted capture's" || fail "phi_a after alignment"
"$TOOLS/mapstat" normal shifted/maps/normal.exr still/maps/normal.exr

# render --capture reads the capture through the fit's warps (warps.json
# beside the maps): the aligned maps re-render the shifted images at 66.6 dB
# (read unaligned, as until session 31: 18.5 dB); a configuration with
# "align" and maps without warps is refused, naming the file
run_ok "render --capture, aligned" "$SVBRDF" render shifted/maps --capture shifted/aligned.json --out shifted/rendered
python3 -c "import json, sys; j = json.load(open('shifted/rendered/render_report.json')); print('psnr', j['psnr_db']); sys.exit(j['psnr_db'] < 60)" &&
    pass "render --capture through the warps: above 60 dB" || fail "render --capture read the images unaligned"
sed 's/^{/{"align": {},/' still/crop.json >still/align.json
expect_error "render --capture, align without the fit's warps" still/unwarped \
    "the configuration aligns its images (\"align\"), and the maps hold no warps of the fit's: cannot open 'still/maps/warps.json'" \
    "$SVBRDF" render still/maps --capture still/align.json --out still/unwarped
# report --capture likewise: each chosen pixel's samples, read through the
# warps, lie on its fit (worst 1.2% of the pixel's brightest sample; read
# unaligned, 73%)
run_ok "report --capture, aligned" "$SVBRDF" report shifted/maps --capture shifted/aligned.json --out shifted/report
python3 - shifted/report/report.html <<'PY' && pass "report --capture through the warps: samples on the fit" ||
import json, sys
html = open(sys.argv[1]).read()
start = html.index('const DATA = ') + len('const DATA = ')
data, _ = json.JSONDecoder().raw_decode(html[start:].replace('<\\/', '</'))
worst = 0
for p in data['pixels']:
    for ring in p['rings']:
        top = max(max(v for v in s['v'] if v is not None) for s in ring['samples'])
        for s in ring['samples']:
            worst = max([worst] + [abs(a - b) / top for a, b in zip(s['fit'], s['v']) if b is not None])
print(len(data['pixels']), 'pixels: samples off their fit by', worst, 'of the brightest at worst')
sys.exit(not data['pixels'] or worst > 0.05)
PY
    fail "report --capture read the images unaligned"

# lamps 3 widths from the sample (synth renders each image's pixel under
# them at the sample's point it shows: the camera moved, the lamps did not)
for kind in shifted still; do
    misalign=
    [ $kind = shifted ] && misalign='"misalign": {"shift_max": 8, "angle_max": 1},'
    cat >near_$kind.json <<JSON
{"scene": "texture", "width": 160, "height": 120, "seed": 3,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 $misalign "light_distance": 3, "flat_field": true, "output": {"folder": "near_$kind", "formats": ["exr"]}}
JSON
    run_ok "synth $kind, lamps 3 widths away" "$SVBRDF" synth --quiet near_$kind.json
    # the lamps by their distance, without the cards
    python3 - near_$kind/fit.json near_$kind/near.json "$kind" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
del j['flat_field']
j['roi'] = {'x': 12, 'y': 12, 'width': 136, 'height': 96}
if sys.argv[3] == 'shifted':
    j['align'] = {'model': 'euclidean'}
json.dump(j, open(sys.argv[2], 'w'))
PY
done
run_ok "fit the shifted capture under near lamps, aligned" "$SVBRDF" fit near_shifted/near.json
python3 "$SRCDIR/tests/warp_check.py" near_shifted/maps/warps.json near_shifted/truth/warps.json 160 120 0.05 &&
    pass "near lamps: registered within 0.05 px RMS" || fail "near lamps: registration"
run_ok "fit the unshifted capture under near lamps" "$SVBRDF" fit near_still/near.json
"$TOOLS/mapstat" normal near_shifted/maps/normal.exr near_still/maps/normal.exr --median-max 0.1 &&
    pass "near lamps: the normals after alignment match the unshifted capture's" ||
    fail "near lamps: the light divided out at the wrong point"
"$TOOLS/mapstat" angle-pi near_shifted/maps/phi_a.exr near_still/maps/phi_a.exr --median-max 0.2 &&
    pass "near lamps: phi_a after alignment matches the unshifted capture's" || fail "near lamps: phi_a"
# the cards alone: align measures the field and registers through it
python3 - near_shifted/fit.json near_shifted/cards.json <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
del j['light_distance']
j['output'] = {'folder': 'maps_cards'}
json.dump(j, open(sys.argv[2], 'w'))
PY
run_ok "align under near lamps, their flat field" "$SVBRDF" align near_shifted/cards.json
python3 "$SRCDIR/tests/warp_check.py" near_shifted/maps_cards/warps.json near_shifted/truth/warps.json 160 120 0.05 &&
    pass "near lamps' flat field: registered within 0.05 px RMS" || fail "near lamps' flat field: registration"

# the same images with a cut-out (alpha 0) that holds a static checkerboard:
# no measurement, so it must not draw the warp (docs/inputs.md, "Alignment";
# read as it is stored, it holds every image still, 6.6 px RMS off)
mkdir -p cut
for f in shifted/capture_*.png; do
    python3 - "$f" "cut/$(basename "$f")" <<'PY' || fail "cut $f"
import os, sys
sys.path.insert(0, os.path.join(os.environ['SRCDIR'], 'tests'))
from pngread import read
from make_png_layouts import png
w, h, ch, bits, rows = read(sys.argv[1])
def px(x, y):
    if 20 <= x < 70 and 30 <= y < 80:
        v = 65535 if (x // 4 + y // 4) % 2 else 0
        return (v, v, v, 0)
    return tuple(rows[y][x * ch:(x + 1) * ch]) + (65535,)
open(sys.argv[2], 'wb').write(png(w, h, 16, 6, [[px(x, y) for x in range(w)] for y in range(h)]))
PY
done
sed 's|capture_%02d.png|../cut/capture_%02d.png|; s|"folder":[[:space:]]*"maps"|"folder": "maps_cut"|' shifted/fit.json >shifted/cut.json
run_ok "align with a cut-out" "$SVBRDF" align shifted/cut.json
python3 "$SRCDIR/tests/warp_check.py" shifted/maps_cut/warps.json shifted/truth/warps.json 160 120 0.05 &&
    pass "a cut-out: registered within 0.05 px RMS" || fail "a cut-out drew the warp"

# an image of another material among them: ECC ends on nothing (correlation
# about 0.1); the run stops naming it, or, with on_failure "skip", goes on
# without aligning it and says so
cat >other.json <<'JSON'
{"scene": "stripes", "width": 160, "height": 120, "rings": [{"theta_i": 45, "n": 10}],
 "output": {"folder": "other", "formats": ["exr"]}}
JSON
run_ok "synth another material" "$SVBRDF" synth --quiet other.json
mkdir -p bad
cp shifted/capture_*.png bad/
cp other/capture_05.png bad/capture_05.png
sed 's/"folder":[[:space:]]*"maps"/"folder": "maps"/' shifted/fit.json >bad/fit.json
sed 's/^{/{"align": {"on_failure": "skip"},/' bad/fit.json >bad/skip.json
expect_error "an image that does not register" bad/maps "inputs[5] ('bad/capture_05.png'): ECC's correlation" \
    "$SVBRDF" align bad/fit.json
run_ok "on_failure skip" "$SVBRDF" align bad/skip.json
grep -q "warning: align: inputs\[5\].*used unaligned" err.txt && pass "the skipped image is named" ||
    fail "the skipped image is named"

# A brushed disc, untextured, that did not move: its highlights turn with
# the light, and ECC, following them, turned the images by 18-90 degrees at
# correlations of 0.93 (the demo's capture did so), which the fit then
# read through (phi_a median error 23.6 deg). Such a warp moves the image's
# corners beyond align.max_motion (a tenth of the diagonal) and is a
# failure: the run stops naming it, or, with on_failure "skip", fits the
# images unaligned, as well as without alignment (measured: 0.022 deg)
cat >disc.json <<'JSON'
{"scene": "disc", "width": 96, "height": 96, "rings": [{"theta_i": 45, "n": 12}], "noise": {"relative": 0.005},
 "seed": 3, "output": {"folder": "disc", "formats": ["exr"]}}
JSON
run_ok "synth a brushed disc" "$SVBRDF" synth --quiet disc.json
expect_error "an untextured disc's highlights are not the rig's motion" none \
    "inputs[1] ('disc/capture_01.png'): the warp moves an image corner by" "$SVBRDF" align disc/fit.json
grep -q "beyond align.max_motion 0.1: ECC followed what moves between the photos" err.txt &&
    pass "the refusal names align.max_motion" || fail "the refusal names align.max_motion: $(cat err.txt)"
sed 's/^{/{"align": {"on_failure": "skip"},/' disc/fit.json >disc/skip.json
run_ok "fit the disc, on_failure skip" "$SVBRDF" fit --quiet disc/skip.json
"$TOOLS/mapstat" angle-pi disc/maps/phi_a.exr disc/truth/phi_a.exr --where disc/truth/anisotropy.exr 1.25 100 \
    --median-max 0.1 --p95-max 0.3 && pass "the disc fitted unaligned: phi_a right" ||
    fail "the disc fitted through warps that followed its highlights"
finish
