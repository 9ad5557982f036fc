#!/bin/sh
# Outliers (fit.outliers, docs/fit.md "Outliers"): a two-ring capture (GGX,
# 0.5% noise) whose photographs 3 and 14 each hold a shadow across part of
# the sample (the samples there at 0.35 of what they were: the rig's arm, a
# person passing) is fitted without the option: the normal's p95 is degrees
# off, as the fit bends to the shadow. With fit.outliers 3 the shadowed
# images are found against each pixel's own fit (their RMS residual over
# the channels above 3 times the pixel's robust noise) and the pixel is
# fitted again without them: the normal, alpha_x and kd back near the
# clean capture's figures, the flag `outliers` on the shadowed columns and
# on few others. The clean capture with the option: few pixels flagged, and
# the others bit for bit as without it. Lamps 3 widths away (each pixel's
# place matters: the whole tile is fitted again): the same. Refused: a
# threshold below 3, and outliers with the estimates alone.
. "$SRCDIR/tests/lib.sh"

# shade.py SRC DST [image:x0:x1]...: SRC's 20 capture PNGs into DST, the
# samples of image k in columns x0..x1-1 at 0.35 of their value
cat >shade.py <<'PY'
import os, sys
sys.path.insert(0, os.path.join(os.environ['SRCDIR'], 'tests'))
from pngread import read
from make_png_layouts import png
src, dst = sys.argv[1], sys.argv[2]
shadows = [tuple(int(v) for v in a.split(':')) for a in sys.argv[3:]]
os.makedirs(dst, exist_ok=True)
for k in range(20):
    w, h, ch, bits, rows = read(f'{src}/capture_{k:02d}.png')
    def f(x):
        return 0.35 if any(k == i and x0 <= x < x1 for i, x0, x1 in shadows) else 1.0
    out = [[tuple(int(rows[y][x * ch + c] * f(x)) for c in range(ch)) for x in range(w)] for y in range(h)]
    open(f'{dst}/capture_{k:02d}.png', 'wb').write(png(w, h, bits, 2 if ch == 3 else 0, out))
PY

for kind in far near; do
    near=
    [ $kind = near ] && near='"light_distance": 3,'
    cat >$kind.json <<JSON
{"scene": "population", "width": 80, "height": 80, "seed": 21,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}],
 "noise": {"relative": 0.005}, "population": {"tilt_max": 10}, $near
 "output": {"folder": "$kind", "formats": ["exr"]}}
JSON
    run_ok "synth ($kind lamps)" "$SVBRDF" synth --quiet $kind.json
    run_ok "shadows in images 3 and 14" python3 shade.py $kind ${kind}_sh 3:0:20 14:40:50
    sed 's|"capture_%02d.png"|"../'${kind}_sh'/capture_%02d.png"|' $kind/fit.json >$kind/shadowed.json
done

run_ok "fit the clean capture" "$SVBRDF" fit --quiet far/fit.json
run_ok "fit the shadowed capture" "$SVBRDF" fit --quiet far/shadowed.json --out far/plain
"$TOOLS/mapstat" normal far/plain/normal.exr far/truth/normal.exr --p95-max 2 >stat.txt &&
    fail "the shadows did not move the fit: $(cat stat.txt)" ||
    pass "without fit.outliers the shadows move the normals: $(cat stat.txt)"
run_ok "fit the shadowed capture, fit.outliers 3" "$SVBRDF" fit far/shadowed.json --set fit.outliers=3 --out far/ol
grep -q "outliers [0-9.]*%" err.txt && pass "the summary counts the pixels with outliers" ||
    fail "the summary does not name outliers"
"$TOOLS/mapstat" normal far/maps/normal.exr far/truth/normal.exr
"$TOOLS/mapstat" normal far/ol/normal.exr far/truth/normal.exr --p95-max 0.25 &&
    pass "fit.outliers: the normals' p95 near the clean capture's" || fail "fit.outliers: normals"
"$TOOLS/mapstat" relative far/ol/alpha_x.exr far/truth/alpha_x.exr --median-max 0.005 --p95-max 0.04 &&
    pass "fit.outliers: alpha_x" || fail "fit.outliers: alpha_x"
"$TOOLS/mapstat" relative far/ol/kd.exr far/truth/kd.exr --median-max 0.015 --p95-max 0.2 &&
    pass "fit.outliers: kd" || fail "fit.outliers: kd"
"$TOOLS/flagfrac" far/ol/flags.exr 0 20 10 --min 0.9 && "$TOOLS/flagfrac" far/ol/flags.exr 40 50 10 --min 0.9 &&
    pass "the shadowed columns carry the flag outliers" || fail "shadowed pixels without the flag"
"$TOOLS/flagfrac" far/ol/flags.exr 50 80 10 --max 0.02 &&
    pass "few clean pixels carry it" || fail "clean pixels flagged outliers"
"$TOOLS/flagfrac" far/ol/flags.exr 0 20 0 --max 0 &&
    pass "outliers do not set masked (the capture's own masking)" || fail "outliers set masked"

# the clean capture: the pixels without the flag are those of the fit without the option
run_ok "fit the clean capture, fit.outliers 3" "$SVBRDF" fit --quiet far/fit.json --set fit.outliers=3 --out far/clean_ol
"$TOOLS/flagfrac" far/clean_ol/flags.exr 0 80 10 --max 0.02 && pass "a clean capture: few pixels with outliers" ||
    fail "a clean capture: many pixels with outliers"
"$TOOLS/mapstat" relative far/clean_ol/alpha_x.exr far/maps/alpha_x.exr --where far/clean_ol/flags.exr 0 1024 \
    --frac-within 0 1 && pass "a clean capture: the pixels without outliers as without the option, bit for bit" ||
    fail "fit.outliers changed pixels it found no outliers in"

# lamps 3 widths away: each pixel's place matters, and the tile is fitted again whole
run_ok "fit the shadowed capture under near lamps, fit.outliers 3" "$SVBRDF" fit --quiet near/shadowed.json \
    --set fit.outliers=3 --out near/ol
"$TOOLS/mapstat" normal near/ol/normal.exr near/truth/normal.exr --p95-max 0.25 &&
    pass "near lamps, fit.outliers: the normals' p95" || fail "near lamps, fit.outliers: normals"

expect_error "fit.outliers below 3" far/low "fit.outliers: 2 robust standard deviations would mask the noise itself" \
    "$SVBRDF" fit far/fit.json --set fit.outliers=2 --out far/low
expect_error "fit.outliers with the estimates alone" far/est "fit.outliers: outliers are found against the full fit" \
    "$SVBRDF" fit far/fit.json --set fit.outliers=3 --set fit.stages=estimate --out far/est
finish
