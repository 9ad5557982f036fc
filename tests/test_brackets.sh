#!/bin/sh
# Exposure brackets (docs/inputs.md, "Exposure brackets"): a two-ring
# capture rewritten as an exposure twice as long would have stored it
# (tests/make_brackets.py: each code doubled, clipped at 65535: 20% of the
# samples saturated), with the originals as its bracket at 0.5 and
# "exposure" 2, fits to the originals' maps byte for byte (doubling a code
# and halving its value are exact in float), and the fit counts as filled
# in exactly the samples the script saturated. Alone, the long exposure
# masks them, alpha_x is far off, and the fit says that brackets would
# fill them (with the bracket it does not). An exposure given wrong (0.55 for
# 0.5) is warned of, naming 0.5. The bracket's exposure from EXIF
# ("exif") fits as the number. Of two brackets, the longer that holds a
# sample fills it, whichever is listed first. Files interleaved as
# auto-bracketing numbers them are taken by the pattern's step. synth
# writes brackets, with the read and shot noise of their own shorter
# exposure, and the fit.json that reads them. A bracket without one light's image
# leaves that light's saturated samples masked; a region of interest below
# the first rows keeps the brackets' streams in step; an aligned capture
# reads them through its warps (render --capture checks it). Refusals: an exposure
# of 1 or more (given, or from EXIF), none, two brackets of one exposure, a list of the wrong
# length, an image of another depth, a missing file (before any work, in
# --dry-run too), float inputs; synth's bracket of 1, or of float images.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 40, "height": 32, "seed": 5,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
mkdir -p c/long
python3 "$SRCDIR/tests/make_brackets.py" c/capture_%02d.png 20 2 c/long/capture_%02d.png >counts.txt ||
    fail "make_brackets"
read -r saturated samples <counts.txt
per_image=$(sed -n 2p counts.txt)
echo "the long exposure saturates $saturated of $samples samples; per image: $per_image"
[ "$saturated" -gt $((samples / 10)) ] && pass "over 10% of the samples saturated" ||
    fail "only $saturated of $samples saturated"

/usr/bin/python3 - <<'PY' || fail "write the configurations"
import json
c = json.load(open('c/fit.json'))
def write(name, folder, **keys):
    d = dict(c)
    d['output'] = {'folder': folder, 'formats': ['exr']}
    d.update(keys)
    json.dump(d, open('c/' + name, 'w'))
write('orig.json', 'maps')
long_inputs = {'pattern': 'long/capture_%02d.png', 'count': 20}
write('long.json', 'maps_long', inputs=long_inputs, exposure=[2] * 20)
br = [{'inputs': {'pattern': 'capture_%02d.png', 'count': 20}, 'exposure': 0.5}]
write('br.json', 'maps_br', inputs=long_inputs, exposure=[2] * 20, brackets=br)
holes = ['capture_%02d.png' % k for k in range(20)]
holes[3] = None
write('holes.json', 'maps_holes', inputs=long_inputs, exposure=[2] * 20,
      brackets=[{'inputs': holes, 'exposure': 0.5}])
roi = {'x': 0, 'y': 8, 'width': 40, 'height': 16}
write('orig_roi.json', 'maps_roi', roi=roi)
write('br_roi.json', 'maps_br_roi', inputs=long_inputs, exposure=[2] * 20, brackets=br, roi=roi)
def bad(name, brackets, **keys):
    write(name, 'bad', inputs=long_inputs, exposure=[2] * 20, brackets=brackets, **keys)
bad('b_one.json', [{'inputs': br[0]['inputs'], 'exposure': 1}])
bad('b_none.json', [{'inputs': br[0]['inputs']}])
bad('b_twice.json', [br[0], dict(br[0])])
bad('b_short.json', [{'inputs': {'pattern': 'capture_%02d.png', 'count': 19}, 'exposure': 0.5}])
gone = ['capture_%02d.png' % k for k in range(20)]
gone[7] = 'nowhere.png'
bad('b_gone.json', [{'inputs': gone, 'exposure': 0.5}])
depth = ['capture_%02d.png' % k for k in range(20)]
depth[5] = '../e8/capture_05.png'
bad('b_depth.json', [{'inputs': depth, 'exposure': 0.5}])
PY

run_ok "fit the originals" "$SVBRDF" fit --quiet c/orig.json
"$SVBRDF" fit c/br.json >out.txt 2>err.txt || fail "fit with the bracket: $(tail -3 err.txt)"
grep -q "fit: brackets: $saturated samples saturated in the inputs taken from shorter exposures" err.txt &&
    pass "the fit fills in the $saturated samples saturated" || fail "filled: $(grep brackets: err.txt)"
same_maps c/maps c/maps_br "long exposure with its bracket against the originals"
grep -q "brackets\[0\]: where the inputs and the bracket both hold" err.txt &&
    fail "the right exposure warned of: $(grep 'both hold' err.txt)" || pass "the right exposure: no warning"
grep -q "of the samples read are saturated" err.txt &&
    fail "with the bracket: a saturation hint: $(grep saturated err.txt)" || pass "with the bracket: no saturation hint"
# the exposure given wrong (0.55 for 0.5): the samples both hold say so
"$SVBRDF" fit --quiet --set 'brackets[0].exposure=0.55' --out c/maps_wrong c/br.json >out.txt 2>err.txt ||
    fail "fit with the wrong exposure: $(tail -3 err.txt)"
grep -q "brackets\[0\]: where the inputs and the bracket both hold a sample ([0-9]* of them), the inputs read 1.1 times the bracket's values over its exposure: its exposure is 0.5, not the 0.55 given" err.txt &&
    pass "a wrong exposure is warned of, naming the right one" || fail "a wrong exposure: $(cat err.txt)"
"$SVBRDF" fit c/long.json >out.txt 2>err.txt || fail "fit the long exposure alone: $(tail -3 err.txt)"
grep -q "fit: 20.32% of the samples read are saturated (at or above saturation_level 65535), and left out: .*given as brackets, fill them in" err.txt &&
    pass "the long exposure alone: the fit points at brackets" || fail "no saturation hint: $(grep saturated err.txt)"
"$TOOLS/mapstat" relative c/maps_long/alpha_x.exr c/truth/alpha_x.exr --p95-max 0.1 >alone.txt 2>&1 &&
    fail "the long exposure alone: alpha_x p95 within 10%: $(tail -1 alone.txt)" ||
    pass "the long exposure alone: alpha_x off ($(tail -1 alone.txt))"
"$TOOLS/mapstat" relative c/maps_br/alpha_x.exr c/truth/alpha_x.exr --p95-max 0.05 &&
    pass "with the bracket: alpha_x p95 within 5%" || fail "with the bracket: alpha_x p95"

# "exif": each bracket image's exposure over its input's, from their EXIF
# settings: the long exposure at ISO 200 and the bracket at ISO 100 (both
# 1/60 s, f/8) make 0.5 and fit to the numbers' maps byte for byte; a
# bracket recording a longer exposure than its input is refused naming both,
# and one recording none naming it
mkdir -p c/xlong c/xshort
for k in 00 01 02 03 04 05 06 07 08 09 10 11 12 13 14 15 16 17 18 19; do
    python3 "$SRCDIR/tests/make_exif.py" c/long/capture_$k.png c/xlong/capture_$k.png 0.0166667 8 200 &&
        python3 "$SRCDIR/tests/make_exif.py" c/capture_$k.png c/xshort/capture_$k.png 0.0166667 8 100 ||
        fail "make_exif $k"
done
/usr/bin/python3 - <<'PY' || fail "write the exif configurations"
import json
c = json.load(open('c/br.json'))
c['inputs'] = {'pattern': 'xlong/capture_%02d.png', 'count': 20}
c['brackets'] = [{'inputs': {'pattern': 'xshort/capture_%02d.png', 'count': 20}, 'exposure': 'exif'}]
c['output'] = {'folder': 'maps_exif', 'formats': ['exr']}
json.dump(c, open('c/br_exif.json', 'w'))
c['inputs'], c['brackets'][0]['inputs'] = c['brackets'][0]['inputs'], c['inputs']
c['output'] = {'folder': 'bad'}
json.dump(c, open('c/br_exif_longer.json', 'w'))
c['inputs'] = {'pattern': 'xlong/capture_%02d.png', 'count': 20}
c['brackets'][0]['inputs'] = {'pattern': 'capture_%02d.png', 'count': 20}
json.dump(c, open('c/br_exif_none.json', 'w'))
PY
run_ok "fit with the bracket's exposure from EXIF" "$SVBRDF" fit --quiet c/br_exif.json
same_maps c/maps_br c/maps_exif "exposure \"exif\" against 0.5"
expect_error "a bracket longer than its input (EXIF)" c/bad \
    "brackets[0].exposure \"exif\": brackets[0].inputs[0] 'c/xlong/capture_00.png' (1/60 s, f/8, ISO 200) is exposed 2 times as long as inputs[0]" \
    "$SVBRDF" fit --quiet c/br_exif_longer.json
expect_error "a bracket whose images record no EXIF" c/bad \
    "brackets[0].exposure \"exif\": brackets[0].inputs[0] 'c/capture_00.png' records no exposure settings (EXIF ExposureTime, FNumber, ISO): give the exposure as a number" \
    "$SVBRDF" fit --quiet c/br_exif_none.json

# two brackets: each saturated sample takes the longest that holds it,
# whatever their order. The long exposure 4 times the originals, brackets
# at 0.5 (twice the originals) and 0.25 (the originals off by 64 codes, so
# that which one filled a sample shows): listed either way, the same maps
mkdir -p c/long4 c/half c/off
python3 "$SRCDIR/tests/make_brackets.py" c/capture_%02d.png 20 4 c/long4/capture_%02d.png >/dev/null &&
    python3 "$SRCDIR/tests/make_brackets.py" c/capture_%02d.png 20 2 c/half/capture_%02d.png >/dev/null &&
    python3 "$SRCDIR/tests/make_brackets.py" c/capture_%02d.png 20 1 c/off/capture_%02d.png 64 >/dev/null ||
    fail "make_brackets (two brackets)"
/usr/bin/python3 - <<'PY' || fail "write the two-bracket configurations"
import json
c = json.load(open('c/br.json'))
c['inputs'] = {'pattern': 'long4/capture_%02d.png', 'count': 20}
c['exposure'] = [4] * 20
half = {'inputs': {'pattern': 'half/capture_%02d.png', 'count': 20}, 'exposure': 0.5}
off = {'inputs': {'pattern': 'off/capture_%02d.png', 'count': 20}, 'exposure': 0.25}
for name, order in (('two', [half, off]), ('two_rev', [off, half]), ('off', [off])):
    c['brackets'] = order
    c['output'] = {'folder': 'maps_' + name, 'formats': ['exr']}
    json.dump(c, open('c/%s.json' % name, 'w'))
PY
for n in two two_rev off; do
    run_ok "fit with brackets: $n" "$SVBRDF" fit --quiet c/$n.json
done
same_maps c/maps_two c/maps_two_rev "two brackets listed either way"
"$SVBRDF" fit --dry-run c/two.json >out.txt 2>err.txt || fail "dry run with two brackets"
grep -q "fit: 2 brackets of shorter exposures (over the inputs': 0.5, 0.25) fill in" err.txt &&
    grep -q "the 20 inputs' headers and their brackets'" err.txt &&
    pass "the fit names the brackets before any work" || fail "the brackets not named: $(cat err.txt)"
cmp -s c/maps_two/kd.exr c/maps_off/kd.exr && fail "the shorter bracket alone fits as the two: kd the same" ||
    pass "the shorter bracket alone fits otherwise (so the longer one filled the samples it holds)"

# interleaved, as auto-bracketing numbers them (each light's long exposure,
# then its bracket): the pattern's step takes every second file, and the
# fit is the lists' byte for byte; step is refused with a glob
mkdir -p c/seq
for k in 00 01 02 03 04 05 06 07 08 09 10 11 12 13 14 15 16 17 18 19; do
    j=$(printf %03d $((10#$k * 2)))
    cp c/long/capture_$k.png c/seq/IMG_$j.png
    cp c/capture_$k.png c/seq/IMG_$(printf %03d $((10#$j + 1))).png
done
/usr/bin/python3 - <<'PY' || fail "write the interleaved configuration"
import json
c = json.load(open('c/br.json'))
c['inputs'] = {'pattern': 'seq/IMG_%03d.png', 'first': 0, 'step': 2, 'count': 20}
c['brackets'] = [{'inputs': {'pattern': 'seq/IMG_%03d.png', 'first': 1, 'step': 2, 'count': 20}, 'exposure': 0.5}]
c['output'] = {'folder': 'maps_seq', 'formats': ['exr']}
json.dump(c, open('c/seq.json', 'w'))
c['brackets'] = [{'inputs': {'glob': 'seq/IMG_*.png', 'step': 2}, 'exposure': 0.5}]
c['output'] = {'folder': 'bad'}
json.dump(c, open('c/b_step_glob.json', 'w'))
PY
run_ok "fit the interleaved files" "$SVBRDF" fit --quiet c/seq.json
same_maps c/maps_br c/maps_seq "every second file by the pattern's step"
expect_error "step with a glob" c/bad 'brackets[0].inputs.step: for a "pattern" only' "$SVBRDF" fit --quiet c/b_step_glob.json

# no bracket image for inputs[3]: its saturated samples stay masked
sat3=$(echo "$per_image" | cut -d' ' -f4)
"$SVBRDF" fit c/holes.json >out.txt 2>err.txt || fail "fit, a bracket without inputs[3]: $(tail -3 err.txt)"
grep -q "fit: brackets: $((saturated - sat3)) samples saturated" err.txt &&
    pass "a bracket without inputs[3]: its $sat3 saturated samples not filled" ||
    fail "a bracket without inputs[3]: $(grep brackets: err.txt), expected $((saturated - sat3))"

run_ok "fit the originals, rows 8 to 23" "$SVBRDF" fit --quiet c/orig_roi.json
run_ok "fit with the bracket, rows 8 to 23" "$SVBRDF" fit --quiet c/br_roi.json
same_maps c/maps_roi c/maps_br_roi "a region below the first rows"

"$SVBRDF" inspect c/br.json >out.txt 2>&1 || fail "inspect with the bracket"
grep -q "1 bracket fills in the inputs' saturated samples: $saturated of them" out.txt &&
    pass "inspect names the filled samples" || fail "inspect: $(sed -n 3p out.txt)"
grep -q "brackets\[0\] (exposure 0.5): the inputs read 1 times its values over its exposure" out.txt &&
    pass "inspect checks the bracket's exposure" || fail "inspect: $(sed -n 4p out.txt)"

# aligned: the brackets are read through their light's warp. The fit's
# warps are measured on the inputs (the long exposure), so its maps are
# not the originals'; the capture read through one set of warps is: the
# originals' fit re-rendered against the bracketed capture (render
# --capture, through the warps.json beside the maps) errs exactly as
# against the originals, map for map.
cat >a.json <<'JSON'
{"scene": "texture", "width": 160, "height": 120, "seed": 3, "rings": [{"theta_i": 45, "n": 10}],
 "misalign": {"shift_max": 8, "angle_max": 1}, "output": {"folder": "a", "formats": ["exr"]}}
JSON
run_ok "synth a shifted capture" "$SVBRDF" synth --quiet a.json
mkdir -p a/long
python3 "$SRCDIR/tests/make_brackets.py" a/capture_%02d.png 10 2 a/long/capture_%02d.png >a_counts.txt ||
    fail "make_brackets (shifted)"
/usr/bin/python3 - <<'PY' || fail "write the aligned configurations"
import json
c = json.load(open('a/fit.json'))
c["roi"] = {"x": 12, "y": 12, "width": 136, "height": 96}
c['align'] = {'model': 'euclidean'}
c['output'] = {'folder': 'maps', 'formats': ['exr']}
json.dump(c, open('a/orig.json', 'w'))
c['inputs'] = {'pattern': 'long/capture_%02d.png', 'count': 10}
c['exposure'] = [2] * 10
c['brackets'] = [{'inputs': {'pattern': 'capture_%02d.png', 'count': 10}, 'exposure': 0.5}]
c['output'] = {'folder': 'maps_br', 'formats': ['exr']}
json.dump(c, open('a/br.json', 'w'))
PY
run_ok "fit the shifted originals" "$SVBRDF" fit --quiet a/orig.json
run_ok "fit the shifted long exposure with its bracket" "$SVBRDF" fit --quiet a/br.json
run_ok "render the originals' fit against the originals" "$SVBRDF" render a/maps --capture a/orig.json --out a/r_orig
run_ok "render the originals' fit against the bracketed capture" "$SVBRDF" render a/maps --capture a/br.json --out a/r_br
cmp -s a/r_orig/render_error.exr a/r_br/render_error.exr &&
    pass "aligned: the bracketed capture read through the warps is the originals'" ||
    fail "aligned: render_error.exr differs"

# synth writes brackets: at irradiance 2 with "brackets": [0.5] its
# bracket images hold the capture at irradiance 1 with a noise draw of
# their own, whose relative term keeps its size in codes (read noise, which
# the sensor adds whatever the exposure): 1% of the irradiance-2 mean, 2%
# of the irradiance-1 capture c's (the same scene and seed). Against c,
# each sample differs by two independent noises of 2% and 1%, whose spread
# over the pixel's mean is sqrt(5) x 1% (the same draw would give 0; a
# bracket with the image's relative noise sqrt(2) x 1%; another scene far
# more); and the fit.json it writes fits them with the bracket, to the
# accuracy of the unsaturated capture
sed 's/"seed": 5,/"seed": 5, "irradiance": 2, "brackets": [0.5],/; s/"folder": "c"/"folder": "s2"/' s.json >s2.json
run_ok "synth with a bracket" "$SVBRDF" synth --quiet s2.json
python3 - "$SRCDIR/tests" <<'PY' && pass "synth's bracket: the irradiance-1 capture with a read noise of its own" ||
import sys
sys.path.insert(0, sys.argv[1])
import pngread
n = 20
imgs = [pngread.read('c/capture_%02d.png' % k)[4] for k in range(n)]
brs = [pngread.read('s2/capture_b1_%02d.png' % k)[4] for k in range(n)]
w, h, ch = pngread.read('c/capture_00.png')[:3]
s2 = cnt = 0
for y in range(h):
    for x in range(w * ch):
        m = sum(imgs[k][y][x] for k in range(n)) / n
        if m < 1000:   # dark samples: the codes' rounding, not the noise
            continue
        for k in range(n):
            d = (brs[k][y][x] - imgs[k][y][x]) / m
            s2 += d * d
            cnt += 1
spread = (s2 / cnt) ** 0.5
print('bracket - capture over the pixel mean: rms %.5f over %d samples (sqrt(5) x 1%% = 0.02236)' % (spread, cnt))
sys.exit(0 if 0.0205 < spread < 0.0245 else 1)
PY
    fail "synth's bracket noise"
# shot noise in a bracket is its own signal's: at exposure 0.25 a sample's
# variance is shot x 0.25 v (in the image's units), so the bracket over
# 0.25 minus the image varies by shot v (1/0.25 + 1) = 5 shot v; a bracket
# whose noise were the image's scaled would give 2 shot v
sed 's/"seed": 5,/"seed": 6, "brackets": [0.25],/; s/"relative": 0.01/"shot": 0.0001/; s/"folder": "c"/"folder": "s3"/' s.json >s3.json
run_ok "synth a shot-noise capture with a bracket" "$SVBRDF" synth --quiet s3.json
python3 - "$SRCDIR/tests" <<'PY' && pass "synth's bracket: shot noise of its own signal" ||
import sys
sys.path.insert(0, sys.argv[1])
import pngread
n, e, shot, top = 20, 0.25, 1e-4, 65535.0
imgs = [pngread.read('s3/capture_%02d.png' % k)[4] for k in range(n)]
brs = [pngread.read('s3/capture_b1_%02d.png' % k)[4] for k in range(n)]
w, h, ch = pngread.read('s3/capture_00.png')[:3]
r = cnt = 0
for y in range(h):
    for x in range(w * ch):
        for k in range(n):
            v = imgs[k][y][x] / top
            if not 0.05 < v < 0.95:   # dark: the codes' rounding; bright: clipped
                continue
            d = brs[k][y][x] / top / e - v
            r += d * d / (shot * v)
            cnt += 1
ratio = r / cnt
print('(bracket / 0.25 - image)^2 over shot v: %.3f over %d samples (5 expected; 2 if scaled)' % (ratio, cnt))
sys.exit(0 if cnt > 1000 and 4.5 < ratio < 5.5 else 1)
PY
    fail "synth's bracket shot noise"
"$SVBRDF" fit s2/fit.json >out.txt 2>err.txt || fail "fit synth's bracketed capture: $(tail -3 err.txt)"
grep -q "fit: 1 bracket of shorter exposure (over the inputs': 0.5)" err.txt &&
    pass "synth's fit.json names the bracket" || fail "synth's fit.json: no bracket named"
"$TOOLS/mapstat" relative s2/maps/alpha_x.exr s2/truth/alpha_x.exr --p95-max 0.05 &&
    pass "synth's bracketed capture: alpha_x p95 within 5%" || fail "synth's bracketed capture: alpha_x p95"

# refusals, before any work
cat >e8.json <<'JSON'
{"scene": "population", "width": 40, "height": 32, "bit_depth": 8,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}], "output": {"folder": "e8"}}
JSON
run_ok "synth an 8-bit capture" "$SVBRDF" synth --quiet e8.json
expect_error "a bracket of exposure 1" c/bad \
    "brackets[0].exposure: 1: a bracket fills in the samples the inputs saturate, so it is shorter" \
    "$SVBRDF" fit --quiet c/b_one.json
expect_error "a bracket without exposure" c/bad "brackets[0].exposure: missing" "$SVBRDF" fit --quiet c/b_none.json
expect_error "two brackets of one exposure" c/bad "brackets[1].exposure: 0.5, as brackets[0]'s" \
    "$SVBRDF" fit --quiet c/b_twice.json
expect_error "a bracket of 19 images" c/bad "brackets[0].inputs: 19 images, but the rings hold 20" \
    "$SVBRDF" fit --quiet c/b_short.json
expect_error "a bracket's file missing" c/bad "brackets[0].inputs[7]: " "$SVBRDF" fit --quiet c/b_gone.json
expect_error "a bracket's file missing, dry run" c/bad "brackets[0].inputs[7]: " \
    "$SVBRDF" fit --quiet --dry-run c/b_gone.json
expect_error "an 8-bit bracket image" c/bad "brackets[0].inputs[5]: 'c/../e8/capture_05.png' is 40x32 RGB 8-bit, the inputs 40x32 RGB 16-bit" \
    "$SVBRDF" fit --quiet c/b_depth.json
cat >f.json <<'JSON'
{"scene": "population", "width": 16, "height": 8, "bit_depth": 32,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}], "output": {"folder": "f"}}
JSON
run_ok "synth a float capture" "$SVBRDF" synth --quiet f.json
/usr/bin/python3 -c "
import json; c = json.load(open('f/fit.json'))
c['brackets'] = [{'inputs': c['inputs'], 'exposure': 0.25}]; c['output'] = {'folder': 'bad'}
json.dump(c, open('f/br.json', 'w'))" || fail "write f/br.json"
expect_error "synth: a bracket of exposure 1" s_bad 'brackets[0]: expected an exposure in [1e-06, 1)' \
    "$SVBRDF" synth --quiet --set 'brackets=[1]' --out s_bad s.json
expect_error "synth: brackets of float images" s_bad 'brackets: float images (bit_depth 32) saturate nowhere' \
    "$SVBRDF" synth --quiet --set 'brackets=[0.5]' --set bit_depth=32 --out s_bad s.json
expect_error "brackets of float images" f/bad "brackets: 'f/capture_00.exr' holds float values, which have no saturated code" \
    "$SVBRDF" fit --quiet f/br.json

finish
