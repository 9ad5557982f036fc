#!/bin/sh
# Missing shots: a photograph that was not taken, or is not to be used (the
# flash did not fire, someone walked through), given as null in a list of
# inputs or named in "missing" of a pattern, glob or stack. Its file is never
# opened, its samples are left out of every stage, and the maps are as
# accurate as the issue asks of a two-ring capture. Checked on a synthetic
# population (two rings of 10, 0.5% noise, tilted normals) with two shots
# removed, one of each ring: the files deleted, so a read of either would
# stop the run. The list, pattern, glob and stack forms give byte-identical maps;
# the dark frame that a shot which did not fire leaves is refused with a
# message that names null; too few photographs left in a ring, an index
# out of range or named twice, a card missing for a photograph, an
# alignment reference that is missing: refused before any work.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 80, "height": 40, "seed": 31,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "population": {"tilt_max": 10},
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit the whole capture" "$SVBRDF" fit c/fit.json --set output.folder=whole
res_whole=$(median_residual)
"$TOOLS/mapstat" relative c/whole/alpha_x.exr c/truth/alpha_x.exr --where c/truth/ks.exr 1e-6 1e9   # for the log
# a dark frame where shot 3 was: what a flash that did not fire leaves
cp c/capture_03.png c/kept_03.png
python3 - <<'PY' || fail "write the dark frame"
import struct, zlib
w, h = 80, 40
raw = b"".join(b"\0" + b"\0\0" * (3 * w) for _ in range(h))
def chunk(t, d):
    return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
open("c/capture_03.png", "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)) +
                                     chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
PY
expect_error "a dark frame names null" c/dark "give the shot as null, a missing shot" \
    "$SVBRDF" fit c/fit.json --set output.folder=dark
rm -f c/capture_03.png c/capture_14.png
expect_error "a deleted shot is not found" c/gone "capture_03.png" "$SVBRDF" fit c/fit.json --set output.folder=gone

# the list form, null at 3 and 14
python3 - <<'PY' || fail "write c/list.json"
import json
d = json.load(open("c/fit.json"))
d["inputs"] = [None if k in (3, 14) else "capture_%02d.png" % k for k in range(20)]
d["output"]["folder"] = "list"
json.dump(d, open("c/list.json", "w"), indent=1)
PY
list=$(python3 -c "import json; print(json.dumps(json.load(open('c/list.json'))['inputs'])[1:-1])")
run_ok "fit, two shots null in the list" "$SVBRDF" fit c/list.json
grep "shots missing" err.txt || fail "fit says the shots are missing"
res_list=$(median_residual)
spec() { "$TOOLS/mapstat" "$@" --where c/truth/ks.exr 1e-6 1e9; }
spec relative c/list/alpha_x.exr c/truth/alpha_x.exr --median-max 0.01 --p95-max 0.05 &&
    spec relative c/list/alpha_y.exr c/truth/alpha_y.exr --median-max 0.01 --p95-max 0.05 &&
    spec relative c/list/ks.exr c/truth/ks.exr --median-max 0.02 &&
    spec relative c/list/kd.exr c/truth/kd.exr --median-max 0.03 &&
    spec angle-pi c/list/phi_a.exr c/truth/phi_a.exr --median-max 0.15 &&
    "$TOOLS/mapstat" normal c/list/normal.exr c/truth/normal.exr --median-max 0.5 &&
    pass "18 of 20 shots: the maps at the two-ring bounds" || fail "18 of 20 shots: accuracy"
# the residual is of the photographs taken: the noise's, as with all 20
awk -v a="${res_list:-1}" -v b="${res_whole:-0}" 'BEGIN {
    printf "median relative residual %s (all 20 shots: %s)\n", a, b; exit !(a <= 0.0075 && a <= 1.1 * b) }' &&
    pass "residual at the noise" || fail "residual at the noise"
# a missing shot is left out at every pixel alike: maps.json names it, and
# it does not flag a pixel masked (nothing here is saturated) ...
"$TOOLS/flagfrac" c/list/flags.exr 0 80 0 --max 0 && pass "no pixel flagged masked for the missing shots" ||
    fail "masked flag"
python3 -c "
import json, sys
m = json.load(open('c/list/maps.json')).get('missing')
print('maps.json missing:', m)
sys.exit(m != [3, 14])" && pass "maps.json names the missing shots" || fail "maps.json missing"
# ... while a sample saturated in a photograph still does (here about a
# tenth of the pixels have a highlight above the level)
run_ok "fit, two shots null, highlights clipped" "$SVBRDF" fit c/list.json --set saturation_level=55000 \
    --set output.folder=clipped
"$TOOLS/flagfrac" c/clipped/flags.exr 0 80 0 --min 0.03 && "$TOOLS/flagfrac" c/clipped/flags.exr 0 80 0 --max 0.5 &&
    pass "saturated samples, and only they, flag their pixels masked" || fail "masked flag of saturated samples"
# re-rendered at the photographs taken; the missing ones have no PSNR
run_ok "render --capture" "$SVBRDF" render c/list --capture c/list.json --out c/relit
python3 - c/relit/render_report.json <<'PY' && pass "PSNR of the 18 photographs, none for the missing" || fail "render --capture"
import json, sys
d = json.load(open(sys.argv[1]))
imgs = d["images"]
gone = [i for i, e in enumerate(imgs) if e["file"] is None]
print("psnr %.2f dB overall, missing %s" % (d["psnr_db"], gone))
assert gone == [3, 14] and all("psnr_db" not in imgs[i] for i in gone)
assert d["psnr_db"] >= 50 and d["worst_psnr_db"] >= 45
PY
# the report's polar plots leave the missing shots out (not masked dots)
run_ok "report --capture" "$SVBRDF" report c/list --capture c/list.json --pixel 3,5 --out c/rep
python3 - c/rep/report.html <<'PY' && pass "report: the two shots marked missing, the others measured" || fail "report"
import json, sys
html = open(sys.argv[1]).read()
data, _ = json.JSONDecoder().raw_decode(html[html.index('const DATA = ') + 13:].replace('<\\/', '</'))
rings = data['pixels'][0]['rings']
gone = [(r, k) for r, ring in enumerate(rings) for k, s in enumerate(ring['samples']) if s.get('missing')]
measured = all(None not in s['v'] for ring in rings for s in ring['samples'] if not s.get('missing'))
print('report: missing', gone, 'the others measured:', measured)
assert gone == [(0, 3), (1, 4)] and measured
PY

# the pattern and glob forms, the same shots missing: the same maps
run_ok "fit, pattern with missing" "$SVBRDF" fit c/fit.json --set 'inputs.missing=[14, 3]' \
    --set output.folder=pattern
same_maps c/list c/pattern "pattern with missing, against the list"
sed 's/"pattern":[[:space:]]*"capture_%02d.png",/"glob": "capture_*.png", "missing": [3, 14]/; /"count":/d' c/fit.json |
    sed 's/"folder":[[:space:]]*"maps"/"folder": "glob"/' >c/glob.json
run_ok "fit, glob with missing" "$SVBRDF" fit c/glob.json
same_maps c/list c/glob "glob with missing, against the list"
python3 "$SRCDIR/tests/make_tiff.py" stack c/stack.tif $(ls c/capture_*.png) || fail "make_tiff stack"
sed 's/"glob": "capture_\*.png"/"stack": "stack.tif"/; s/"folder": "glob"/"folder": "stack"/' c/glob.json >c/stack.json
run_ok "fit, an 18-page stack with missing" "$SVBRDF" fit c/stack.json
same_maps c/list c/stack "an 18-page stack with missing, against the list"

# an exposure list holds null where a shot is missing
exps=$(python3 -c "print(', '.join('null' if k in (3, 14) else '1' for k in range(20)))")
run_ok "fit, exposures null where missing" "$SVBRDF" fit c/list.json --set "exposure=[$exps]" --set output.folder=exp
same_maps c/list c/exp "exposures of 1, null where missing, against none given"

# inspect lists the missing shots where their light was
run_ok "inspect --json" "$SVBRDF" inspect c/list.json --json
python3 -c "
import json, sys
d = json.load(open('$work/out.txt'))
m = [i for i, e in enumerate(d['inputs']) if e['file'] is None]
print('inspect: missing', m, 'ring', [d['inputs'][i]['ring'] for i in m])
sys.exit(0 if m == [3, 14] and [d['inputs'][i]['ring'] for i in m] == [0, 1] else 1)" &&
    pass "inspect names the missing shots" || fail "inspect --json"

expect_error "a ring left with too few" c/bad1 "inputs: ring 1 (images 10 to 19) has 6 of its 10 shots missing (the first inputs[10]): a ring needs at least 5 photographs" \
    "$SVBRDF" fit c/fit.json --set 'inputs.missing=[3, 10, 11, 12, 13, 14, 15]' --set output.folder=bad1
expect_error "an index beyond the pattern" c/bad2 "inputs.missing: image 20, but the pattern names 20 (0 to 19)" \
    "$SVBRDF" fit c/fit.json --set 'inputs.missing=[3, 20]' --set output.folder=bad2
expect_error "an index named twice" c/bad3 "inputs.missing[1]: image 3 is named twice" \
    "$SVBRDF" fit c/fit.json --set 'inputs.missing=[3, 3, 14]' --set output.folder=bad3
expect_error "an index not whole" c/bad8 "inputs.missing[0]: expected an image index 0 to 511, got 2.5" \
    "$SVBRDF" fit c/fit.json --set 'inputs.missing=[2.5]' --set output.folder=bad8
expect_error "a glob that matches the missing too" c/bad4 "matches 18 files" sh -c \
    "sed 's/\"missing\": \[3, 14\]/\"missing\": [3]/; s/\"folder\": \"glob\"/\"folder\": \"bad4\"/' c/glob.json >c/bad4.json && \"$SVBRDF\" fit c/bad4.json"
expect_error "a stack's pages and the missing beyond a capture" c/bad10 "inputs: 500 images and 13 missing, more than a capture's 512" \
    "$SVBRDF" fit c/stack.json --set inputs.count=500 --set 'inputs.missing=[0,1,2,3,4,5,6,7,8,9,10,11,12]' --set output.folder=bad10
expect_error "the alignment's reference missing" c/bad5 "align.reference: inputs[3] is missing" \
    "$SVBRDF" fit c/list.json --set 'align={"reference": 3}' --set output.folder=bad5
expect_error "a card missing for a photograph" c/bad6 "flat_field.inputs[5]: missing, but inputs[5] is a photograph" \
    "$SVBRDF" fit c/list.json --set "flat_field={\"inputs\": [$(echo "$list" | sed 's/"capture_05.png"/null/')]}" \
    --set output.folder=bad6
expect_error "an exposure null for a photograph" c/bad9 "exposure[2]: null, but inputs[2] is a photograph" \
    "$SVBRDF" fit c/list.json --set "exposure=[$(echo "$exps" | sed 's/^1, 1, 1,/1, 1, null,/')]" --set output.folder=bad9
expect_error "not a file name" c/bad7 "inputs[2]: expected a file name, or null for a missing shot, got a number" sh -c \
    "sed 's/\"capture_02.png\"/7/; s/\"folder\": \"list\"/\"folder\": \"bad7\"/' c/list.json >c/bad7.json && \"$SVBRDF\" fit c/bad7.json"
finish
