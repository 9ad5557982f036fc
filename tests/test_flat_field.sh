#!/bin/sh
# Flat field: lights near the sample (three image widths from its centre:
# the inverse square and the cosine at each pixel, 0.6-1.7 times the
# centre's light on a flat card over the image, and each pixel sees the
# light from its own direction) on a population of anisotropic lobes, two
# rings, 0.5% noise, with a white card photographed under each light
# (svbrdf synth's flat_field). With flat_field and light_distance each
# image's field is fitted to its card and divided out (its cosine taken
# back out, the fit has it): the maps are as accurate as the issue asks of
# a two-ring capture and the residual is the noise; with the field alone
# the directions are the ring's (the normal 2 degrees off); with neither
# the light's fall-off is taken for the material too.
# With per_image too, the white patch is seen through the field (its scales
# the shots', not the patch's fall-off). A fit's roi in a corner reads the
# whole card's field; a card that covers
# part of its photographs is fitted within flat_field.region (and stops
# the run without it). Refusals: a card list of the wrong length, a card of
# another size, a dark card, a degree out of range, a region without the
# centre or outside the images. With the rig's axis off the images' centre
# (light_centre) each field is 1 at the axis, with light_distance or
# without; a region must hold the axis.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 64, "height": 48, "seed": 14,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "population": {"tilt_max": 10},
 "light_distance": 3, "flat_field": true,
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth, the lights near, a card under each" "$SVBRDF" synth --quiet s.json
[ -f c/capture_card_19.png ] && grep -q '"flat_field"' c/fit.json && pass "synth writes the cards and names them in fit.json" ||
    fail "synth's cards"
run_ok "fit with the flat field" "$SVBRDF" fit c/fit.json
grep "flat field from the card.s images, divided out: degree 3" err.txt || fail "fit names the field it divided out"
two_ring_accuracy c/maps c/truth 0.0075 &&
    pass "flat field: the two-ring accuracy, residual within 1.5x the noise" || fail "flat field accuracy"
field=$(sed -n 's/.*divided out: degree 3: the light over the region from \([0-9.]*\) (inputs\[\([0-9]*\)\]) to \([0-9.]*\) (inputs\[\([0-9]*\)\]).*/\1 \2 \3 \4/p' err.txt)
run_ok "inspect with the flat field" "$SVBRDF" inspect --json c/fit.json
python3 - out.txt $field <<'PY' && pass "inspect --json: the field's range fit printed, within 1% of the truth's" || fail "inspect's flat_field"
import json, math, sys
f = json.load(open(sys.argv[1]))["flat_field"]
lo, lo_k, hi, hi_k = float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), int(sys.argv[5])
# the truth: lights 3 widths from the centre, the inverse square (docs/synth.md)
# on the 17 x 17 points the fit looks at
W, H, D = 64, 48, 3 * 64
rings = [(30, 10, 0), (60, 10, 9)]
true = []
for theta, n, phi0 in rings:
    for j in range(n):
        t, p = math.radians(theta), math.radians(phi0 + 360.0 * j / n)
        L = (D * math.sin(t) * math.cos(p), D * math.sin(t) * math.sin(p), D * math.cos(t))
        for gy in range(17):
            for gx in range(17):
                x, y = int(gx / 16 * (W - 1)), int(gy / 16 * (H - 1))
                P = (x + 0.5 - W / 2, H / 2 - (y + 0.5))
                r = math.sqrt((L[0] - P[0]) ** 2 + (L[1] - P[1]) ** 2 + L[2] ** 2)
                # the inverse square, and the card's cosine (L_z / r) over the centre's (L_z / D)
                true.append((D / r) ** 3)
print("inspect: flat_field %s; the truth's range %.4f to %.4f" % (f, min(true), max(true)))
sys.exit(not (f["degree"] == 3 and abs(f["least"] - lo) < 1e-4 and f["least_image"] == lo_k and
              abs(f["largest"] - hi) < 1e-4 and f["largest_image"] == hi_k and
              abs(lo / min(true) - 1) < 0.01 and abs(hi / max(true) - 1) < 0.01))
PY
run_ok "render --capture through the field" "$SVBRDF" render c/maps --capture c/fit.json --out c/rendered
psnr=$(sed -n 's/.*images: PSNR \([0-9.]*\) dB overall.*/\1/p' out.txt)
awk -v p="${psnr:-0}" 'BEGIN { printf "re-rendered capture: PSNR %s dB overall\n", p; exit !(p >= 50) }' &&
    pass "render --capture reads the capture through the field (PSNR at least 50 dB)" || fail "render --capture"
without_field() { # IN OUT FOLDER: the configuration IN without its flat_field and its
    # light_distance (nothing known of the light's fall-off), maps to FOLDER
    python3 - "$@" <<'PY' || fail "write $2 without the field"
import json, sys
d = json.load(open(sys.argv[1]))
del d["flat_field"]
del d["light_distance"]
d["output"]["folder"] = sys.argv[3]
json.dump(d, open(sys.argv[2], "w"))
PY
}
without_field c/fit.json c/none.json none
run_ok "fit the same capture without the field" "$SVBRDF" fit c/none.json
awk -v r="$(median_residual)" 'BEGIN { printf "without: median relative residual %s\n", r; exit !(r >= 0.015) }' &&
    pass "without the field the residual is the fall-off (3x the noise)" || fail "residual without the field"
"$TOOLS/mapstat" normal c/none/normal.exr c/truth/normal.exr --median-max 1
[ $? -eq 1 ] && pass "without the field the normal is off (the fall-off taken for a tilt)" ||
    fail "the fall-off should tilt the normal without the field (median above 1 degree)"
# the field alone: the strength evened, each light's direction the ring's
run_ok "fit with the field, without light_distance" "$SVBRDF" fit c/fit.json --set light_distance=0 --out c/fieldonly
"$TOOLS/mapstat" normal c/fieldonly/normal.exr c/truth/normal.exr --median-max 1
[ $? -eq 1 ] && pass "the field without light_distance: the normal off (the directions the ring's)" ||
    fail "the field alone should leave the normal off (median above 1 degree)"

# the fit's region of interest in a corner, away from the centre where
# each field is 1: the field is still fitted to the whole card
run_ok "fit a corner with the flat field" "$SVBRDF" fit c/fit.json --set 'roi={"x": 0, "y": 0, "width": 24, "height": 20}' \
    --out c/corner
"$SVBRDF" render c/corner --capture c/fit.json --set 'roi={"x": 0, "y": 0, "width": 24, "height": 20}' --out c/corner-r >out.txt 2>err.txt
psnr=$(sed -n 's/.*images: PSNR \([0-9.]*\) dB overall.*/\1/p' out.txt)
awk -v p="${psnr:-0}" 'BEGIN { printf "corner re-rendered: PSNR %s dB overall\n", p; exit !(p >= 50) }' &&
    pass "a region of interest off the centre: the field as for the whole (PSNR at least 50 dB)" ||
    fail "the corner's field"

# a card that covers only part of its photographs (black beyond x 8..55,
# y 4..43): flat_field.region keeps the fit to it
python3 - "$SRCDIR/tests" <<'PY' || fail "write the partial cards"
import struct, sys, zlib
sys.path.insert(0, sys.argv[1])
import pngread
def write(path, w, h, rows):
    raw = b"".join(b"\0" + b"".join(struct.pack(">H", v) for v in r) for r in rows)
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)) +
                           chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
for k in range(20):
    w, h, ch, bits, rows = pngread.read("c/capture_card_%02d.png" % k)
    out = [tuple(v if 8 <= i // 3 < 56 and 4 <= y < 44 else 0 for i, v in enumerate(r)) for y, r in enumerate(rows)]
    write("c/part_%02d.png" % k, w, h, out)
PY
run_ok "fit with a partial card and its region" "$SVBRDF" fit c/fit.json --set flat_field.inputs.pattern=part_%02d.png \
    --set 'flat_field.region={"x": 8, "y": 4, "width": 48, "height": 40}' --out c/part
"$TOOLS/mapstat" relative c/part/alpha_x.exr c/truth/alpha_x.exr --median-max 0.01 --p95-max 0.05 &&
    "$TOOLS/mapstat" normal c/part/normal.exr c/truth/normal.exr --median-max 0.5 &&
    pass "a partial card within its region: the same accuracy" || fail "the partial card"
expect_error "a partial card without its region" c/part2 "the field fitted to the card falls to" \
    "$SVBRDF" fit c/fit.json --set flat_field.inputs.pattern=part_%02d.png --out c/part2

# the field and per_image together: a flash that also fires unevenly, a
# white patch at the image's edge (where each near light falls off its own
# way): the patch is seen through the field, so its scales are the shots'
cat >p.json <<'JSON'
{"scene": "population", "width": 80, "height": 40, "seed": 15,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "population": {"tilt_max": 10},
 "light_distance": 3, "flat_field": true,
 "light_scale": [1.0197, 1.0387, 1.0472, 1.0708, 1.0384, 1.0676, 0.9246, 0.9945, 1.0709, 1.0238,
                 1.0641, 0.9381, 0.9951, 0.9595, 1.007, 1.0118, 0.9221, 0.9547, 0.9647, 1.0666],
 "white_patch": {"x": 48, "y": 0, "width": 32, "height": 36, "albedo": 0.8},
 "output": {"folder": "p", "formats": ["exr"]}}
JSON
run_ok "synth, near lights, uneven shots, a patch" "$SVBRDF" synth --quiet p.json
patch='calibration={"white": {"x": 49, "y": 1, "width": 30, "height": 34, "albedo": 0.8, "per_image": true}}'
run_ok "fit with the field and per_image" "$SVBRDF" fit p/fit.json --set "$patch" --out p/both
without_field p/fit.json p/nofield.json nofield
run_ok "fit with per_image alone" "$SVBRDF" fit p/nofield.json --set "$patch"
light_scales p.json p/both/maps.json 0.005 &&
    "$TOOLS/mapstat" relative p/both/alpha_x.exr p/truth/alpha_x.exr --where p/truth/ks.exr 1e-6 1e9 --median-max 0.01 --p95-max 0.05 &&
    pass "the patch seen through the field: the shots' scales within 0.5%, alpha_x at the two-ring bounds" ||
    fail "the field and per_image together"
light_scales p.json p/nofield/maps.json 0.05
[ $? -eq 1 ] && pass "per_image without the field takes the patch's fall-off for the shots' (more than 5% off)" ||
    fail "per_image without the field should be off"

# the rig's axis off the images' centre (light_centre [18, 34.5]): each
# field is 1 there, where every light of a ring is as far, and the
# directions are from there; the field alone is then taken as 1 there too
sed -e 's/"light_distance": 3,/"light_distance": 3, "light_centre": [18, 34.5],/' -e 's/"folder": "c"/"folder": "ax"/' s.json >ax.json
run_ok "synth, the rig's axis at (18, 34.5), a card under each light" "$SVBRDF" synth --quiet ax.json
run_ok "fit with the flat field around the axis" "$SVBRDF" fit ax/fit.json
grep -q "of that at the rig's axis at (18, 34.5) (light_centre)" err.txt &&
    pass "the field is 1 at the rig's axis" || fail "the field's axis: $(cat err.txt)"
two_ring_accuracy ax/maps ax/truth 0.0075 &&
    pass "the field around light_centre: the two-ring accuracy, residual within 1.5x the noise" ||
    fail "the field around light_centre"
run_ok "the field alone, 1 at the axis" "$SVBRDF" fit ax/fit.json --set light_distance=0 --out ax/field
at=$(median_residual)
run_ok "the field alone, 1 at the images' centre" "$SVBRDF" fit ax/fit.json --set light_distance=0 --set light_centre=null \
    --out ax/mid
mid=$(median_residual)
awk -v a="$at" -v m="$mid" 'BEGIN { printf "the field alone: median residual %s, 1 at the axis; %s, 1 at the images'\'' centre\n", a, m
    exit !(a <= 0.9 * m) }' && pass "the field alone is taken as 1 at light_centre (the residual below 0.9x)" ||
    fail "the field alone should be 1 at light_centre"
expect_error "a card region without the axis" ax/bad "does not hold the rig's axis at (18, 34.5) (light_centre)" \
    "$SVBRDF" fit ax/fit.json --set 'flat_field.region={"x": 20, "y": 0, "width": 44, "height": 48}' --out ax/bad

# refusals, each before any work
expect_error "a card region without the centre" c/bad6 "does not hold the images' centre" \
    "$SVBRDF" fit c/fit.json --set 'flat_field.region={"x": 0, "y": 0, "width": 20, "height": 20}' --out c/bad6
expect_error "a card region outside the images" c/bad7 "flat_field.region: x 10, y 0, 60x48 lies outside the card's 64x48 images" \
    "$SVBRDF" fit c/fit.json --set 'flat_field.region={"x": 10, "y": 0, "width": 60, "height": 48}' --out c/bad7
expect_error "a card list of the wrong length" c/bad1 "flat_field.inputs: 19 images, but the rings hold 20" \
    "$SVBRDF" fit c/fit.json --set flat_field.inputs.count=19 --out c/bad1
expect_error "degree out of range" c/bad2 "flat_field.degree" \
    "$SVBRDF" fit c/fit.json --set flat_field.degree=5 --out c/bad2
python3 - <<'PY' || fail "write the odd cards"
import struct, zlib
def png(path, w, h, value):
    raw = b"".join(b"\0" + struct.pack(">H", value) * (3 * w) for _ in range(h))
    def chunk(t, d):
        return struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d) & 0xffffffff)
    open(path, "wb").write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 2, 0, 0, 0)) +
                           chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
png("c/small_card.png", 32, 48, 20000)
png("c/dark_card.png", 64, 48, 0)
data = open("c/small_card.png", "rb").read()   # its header whole, its rows cut short
open("c/cut_card.png", "wb").write(data[:len(data) - 40])
PY
expect_error "a card of another size" c/bad3 "flat_field: the card's images are 32x48, the inputs 64x48" sh -c \
    "python3 -c \"import json; d = json.load(open('c/fit.json')); d['flat_field']['inputs'] = ['small_card.png'] * 20; d['output']['folder'] = 'bad3'; json.dump(d, open('c/bad3.json', 'w'))\" && \"$SVBRDF\" fit c/bad3.json"
# refused from the images' headers, before the pass over the cards would
# read the cut one's rows (and stop on those instead)
expect_error "a card of another size, one cut short" c/bad8 "flat_field: the card's images are 32x48, the inputs 64x48" sh -c \
    "python3 -c \"import json; d = json.load(open('c/fit.json')); d['flat_field']['inputs'] = ['small_card.png'] * 19 + ['cut_card.png']; d['output']['folder'] = 'bad8'; json.dump(d, open('c/bad8.json', 'w'))\" && \"$SVBRDF\" fit c/bad8.json"
expect_error "a dark card" c/bad4 "flat_field.inputs[0]: 'c/dark_card.png': every sample is at or below the black level" sh -c \
    "python3 -c \"import json; d = json.load(open('c/fit.json')); d['flat_field']['inputs'] = ['dark_card.png'] * 20; d['output']['folder'] = 'bad4'; json.dump(d, open('c/bad4.json', 'w'))\" && \"$SVBRDF\" fit c/bad4.json"
expect_error "synth: lights over the sample" c/bad5 "light_distance: 0.5 image widths" \
    "$SVBRDF" synth s.json --set light_distance=0.5 --set output.folder=c/bad5
finish
