#!/bin/sh
# Inputs that only OpenCV reads (docs/inputs.md, "Other formats"): the same
# capture re-encoded as TIFF by OpenCV alone (tests/cv_convert), 16-bit RGB
# and 8-bit gray, fits to maps identical, byte for byte, to those of the PNG
# originals (read by the engine's own libpng reader). The stripes scene has
# three colours, so a red-blue exchange in the reader (OpenCV hands out BGR)
# changes kd and ks and shows. An EXIF orientation tag is not applied
# (docs/inputs.md): JPEGs tagged "rotated 90 degrees" fit to the maps of the
# same JPEGs untagged. A float TIFF (the PNGs' values, code / 65535) fits
# to the PNGs' maps byte for byte; an alpha channel
# is read as opacity (an opaque TIFF fits to the PNGs' maps, a transparent
# column is masked; in a TIFF mask, transparent is background). Skipped in a build without OpenCV.
. "$SRCDIR/tests/lib.sh"

if [ ! -x "$TOOLS/cv_convert" ]; then
    echo "SKIP: built without OpenCV (tests/cv_convert not built)"
    exit 77
fi

stripes_converted rgb16 3 16 tif "TIFF through OpenCV" "$TOOLS/cv_convert"
stripes_converted gray8 1 8 tif "TIFF through OpenCV" "$TOOLS/cv_convert"

# the gray capture as JPEG, then the same files with an EXIF APP1 segment
# right after the SOI marker: a little-endian TIFF block whose one IFD
# entry is Orientation (0x0112, SHORT) = 6, "rotate 90 degrees clockwise"
mkdir -p gray8/jpg gray8/jpgx
for f in gray8/capture_*.png; do
    b=$(basename "$f" .png)
    "$TOOLS/cv_convert" "$f" gray8/jpg/$b.jpg || fail "cv_convert $f jpg"
    python3 - gray8/jpg/$b.jpg gray8/jpgx/$b.jpg <<'PY' || fail "tag $b.jpg"
import struct, sys
data = open(sys.argv[1], "rb").read()
assert data[:2] == b"\xff\xd8"
tiff = b"II*\x00" + struct.pack("<I", 8) + struct.pack("<H", 1) + \
    struct.pack("<HHIHH", 0x0112, 3, 1, 6, 0) + struct.pack("<I", 0)
body = b"Exif\x00\x00" + tiff
open(sys.argv[2], "wb").write(data[:2] + b"\xff\xe1" + struct.pack(">H", len(body) + 2) + body + data[2:])
PY
done
for d in jpg jpgx; do
    fit_json_for gray8 $d jpg
    run_ok "fit gray8 ($d)" "$SVBRDF" fit --quiet gray8/fit_$d.json
done
same_maps gray8/maps_jpg gray8/maps_jpgx "JPEG tagged orientation 6 read as stored"

for mode in float alpha holes; do
    mkdir -p $mode
    for f in rgb16/capture_*.png; do
        "$TOOLS/cv_convert" "$f" "$mode/$(basename "$f" .png).tif" $mode || fail "cv_convert $f $mode"
    done
    sed "s|capture_%02d.png|../$mode/capture_%02d.tif|" rgb16/fit.json >rgb16/fit_$mode.json
done
# float (a raw converter's linear TIFF): the values code / 65535, read as
# OpenEXR's are, so the maps of the PNGs, byte for byte
run_ok "fit a float TIFF capture" "$SVBRDF" fit --quiet --out rgb16/maps_float rgb16/fit_float.json
same_maps rgb16/maps rgb16/maps_float "float TIFF"
# alpha (docs/inputs.md): opaque, the maps of the PNGs; transparent (the
# first column of every image), those pixels' samples masked (flag bit 0) and
# no other pixel's
run_ok "fit a TIFF capture with opaque alpha" "$SVBRDF" fit --quiet --out rgb16/maps_alpha rgb16/fit_alpha.json
same_maps rgb16/maps rgb16/maps_alpha "TIFF with opaque alpha"
run_ok "fit a TIFF capture with a transparent column" "$SVBRDF" fit --quiet --out rgb16/maps_holes \
    rgb16/fit_holes.json
"$TOOLS/flagfrac" rgb16/maps_holes/flags.exr 0 1 0 --min 1 && pass "transparent column masked" ||
    fail "transparent column masked"
"$TOOLS/flagfrac" rgb16/maps_holes/flags.exr 1 24 0 --max 0 && pass "opaque columns not masked" ||
    fail "opaque columns not masked"
# a mask image with alpha through OpenCV (a TIFF cut-out): white everywhere,
# its first column transparent, so background there and nowhere else
python3 - <<'PY' || fail "write the white mask"
import os, sys
sys.path.insert(0, os.path.join(os.environ['SRCDIR'], 'tests'))
from make_png_layouts import png
open('white.png', 'wb').write(png(24, 16, 8, 0, [[(255,)] * 24] * 16))
PY
"$TOOLS/cv_convert" white.png cutout.tif cutout || fail "cv_convert cutout"
sed 's/^{/{"mask": "..\/cutout.tif",/' rgb16/fit.json >rgb16/fit_cutout.json
run_ok "fit with a TIFF cut-out mask" "$SVBRDF" fit --quiet --out rgb16/maps_cutout rgb16/fit_cutout.json
"$TOOLS/flagfrac" rgb16/maps_cutout/flags.exr 0 1 8 --min 1 && pass "TIFF mask: transparent is background" ||
    fail "TIFF mask: transparent is background"
"$TOOLS/flagfrac" rgb16/maps_cutout/flags.exr 1 24 8 --max 0 && pass "TIFF mask: opaque white is fitted" ||
    fail "TIFF mask: opaque white is fitted"
finish
