#!/bin/sh
# Per-image exposure: declaring every image exposed twice as long divides
# the linear values by 2, so kd and ks come out halved and the geometry is
# unchanged (on a two-ring capture, where ks is determined; float rounding
# may still move a few pixels, hence medians); a wrong number of exposures,
# a word other than "exif", and "exif" on photos recording no EXIF are
# refused by name (tests/test_opencv_inputs.sh fits "exif" JPEGs). PNGs
# with an eXIf chunk (tests/make_exif.py), inputs[3] at ISO 200 and the
# others at ISO 100: "exif" fits them to the maps of the numbers [1, 1, 1,
# 2, 1, ...] byte for byte (a reader that missed the chunk would refuse).
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 24, "height": 24, "noise": {"relative": 0.01},
 "rings": [{"theta_i": 30, "n": 8}, {"theta_i": 60, "n": 8}], "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
/usr/bin/python3 -c "
import json; c = json.load(open('c/fit.json'))
c['exposure'] = [2.0] * 16; c['output'] = {'folder': 'twice', 'formats': ['exr']}
json.dump(c, open('c/twice.json', 'w'))
c['exposure'] = [1.0] * 15; c['output'] = {'folder': 'bad'}
json.dump(c, open('c/bad.json', 'w'))
c['exposure'] = 'auto'
json.dump(c, open('c/word.json', 'w'))
c['exposure'] = 'exif'
json.dump(c, open('c/exif.json', 'w'))"
run_ok "fit" "$SVBRDF" fit --quiet c/fit.json
run_ok "fit, exposure 2" "$SVBRDF" fit --quiet c/twice.json
for q in kd ks; do
    "$TOOLS/mapstat" relative c/twice/$q.exr c/maps/$q.exr --channel G --scale 2 --median-max 1e-4 &&
        pass "$q halved" || fail "$q not halved"
done
"$TOOLS/mapstat" angle-pi c/twice/phi_a.exr c/maps/phi_a.exr --median-max 1e-3 && pass "phi_a unchanged" || fail "phi_a changed"
expect_error "wrong number of exposures" c/bad "exposure: 15 values, expected 16 (one per input)" "$SVBRDF" fit --quiet c/bad.json
expect_error "exposure a word" c/bad 'exposure: expected an array of numbers, one per input, or "exif", got a string' \
    "$SVBRDF" fit --quiet c/word.json
# synth's PNGs record no EXIF: "exif" is refused naming the first
expect_error "exposure exif on PNGs" c/bad "exposure \"exif\": inputs[0] 'c/capture_00.png' records no exposure settings" \
    "$SVBRDF" fit --quiet c/exif.json
mkdir -p c/exif
for f in c/capture_*.png; do
    iso=100
    [ "$(basename "$f")" = capture_03.png ] && iso=200
    python3 "$SRCDIR/tests/make_exif.py" "$f" "c/exif/$(basename "$f")" 0.0166667 8 $iso || fail "make_exif $f"
done
/usr/bin/python3 -c "
import json; c = json.load(open('c/fit.json'))
c['inputs'] = {'pattern': 'exif/capture_%02d.png', 'count': 16}
c['exposure'] = 'exif'; c['output'] = {'folder': 'png_exif', 'formats': ['exr']}
json.dump(c, open('c/png_exif.json', 'w'))
c['exposure'] = [1, 1, 1, 2] + [1] * 12; c['output'] = {'folder': 'png_exif_num', 'formats': ['exr']}
json.dump(c, open('c/png_exif_num.json', 'w'))"
run_ok "fit PNGs with eXIf, exposure exif" "$SVBRDF" fit --quiet c/png_exif.json
run_ok "fit the same PNGs, exposure as numbers" "$SVBRDF" fit --quiet c/png_exif_num.json
same_maps c/png_exif c/png_exif_num "PNG eXIf exposure (ISO 200 against 100 on inputs[3])"
/usr/bin/python3 -c "
import json; c = json.load(open('c/png_exif_num.json'))
del c['exposure']
json.dump(c, open('c/png_exif_none.json', 'w'))"
"$SVBRDF" fit --quiet --out c/png_exif_none c/png_exif_none.json 2>none_err.txt || fail "fit PNGs with eXIf, no exposure"
grep -qF "inputs[3] 'c/exif/capture_03.png' was shot at 1/60 s, f/8, ISO 200 and inputs[0] at 1/60 s, f/8, ISO 100" none_err.txt &&
    pass "PNGs whose eXIf settings differ, no exposure given: warned" || fail "PNG eXIf, no exposure: $(cat none_err.txt)"
finish
