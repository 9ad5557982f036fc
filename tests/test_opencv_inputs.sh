#!/bin/sh
# Inputs other than PNG, PPM and OpenEXR (docs/inputs.md, "Other formats":
# TIFF through libtiff where the build has it, the rest through OpenCV): the
# same capture re-encoded as TIFF by OpenCV alone (tests/cv_convert), 16-bit RGB
# and 8-bit gray, fits to maps identical, byte for byte, to those of the PNG
# originals (read by the engine's own libpng reader). The stripes scene has
# three colours, so a red-blue exchange in the reader (OpenCV hands out BGR)
# changes kd and ks and shows. An EXIF orientation tag is not applied
# (docs/inputs.md): JPEGs tagged "rotated 90 degrees" fit to the maps of the
# same JPEGs untagged. A float TIFF (the PNGs' values, code / 65535) fits
# to the PNGs' maps byte for byte; an alpha channel
# is read as opacity (an opaque TIFF fits to the PNGs' maps, a transparent
# column is masked; in a TIFF mask, transparent is background). TIFF layouts
# that OpenCV cannot write (tests/make_tiff.py writes them) are read, or,
# without libtiff, refused where OpenCV would read them wrong; BigTIFF is
# read; of a TIFF holding several photographs the first is read, with a
# warning, and one whose first image is a preview (a DNG) or a camera's raw
# mosaic is refused. A file OpenCV refuses is refused with OpenCV's reason.
# Skipped in a build without OpenCV.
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
# a JPEG's codes are sRGB-encoded by the format's use: fitted as linear (the
# default transfer) is warned of, naming the file; with "transfer": "srgb", not
"$SVBRDF" fit --quiet --out gray8/maps_jpg gray8/fit_jpg.json 2>jpg_err.txt || fail "fit gray8 (jpg)"
grep -q "inputs\[0\] 'gray8/jpg/capture_00.jpg' says its codes are sRGB-encoded (a JFIF or EXIF JPEG), but transfer is \"linear\"" \
    jpg_err.txt && pass "a JPEG fitted as linear is warned of" || fail "a JPEG fitted as linear: $(cat jpg_err.txt)"
sed 's|"transfer":[^,]*,|"transfer": "srgb",|' gray8/fit_jpg.json >gray8/fit_jpg_srgb.json
grep -q '"transfer": "srgb"' gray8/fit_jpg_srgb.json || fail "fit_jpg_srgb.json not made"
"$SVBRDF" fit --quiet --out gray8/maps_jpg_srgb gray8/fit_jpg_srgb.json 2>jpg_err.txt || fail "fit gray8 (jpg, srgb)"
[ ! -s jpg_err.txt ] && pass "a JPEG fitted as sRGB: no warning" || fail "a JPEG fitted as sRGB: $(cat jpg_err.txt)"

# EXIF exposure settings (tests/make_exif.py): the same JPEGs recording
# 1/60 s, f/8, ISO 100, but inputs[5] and [7] 1/125 s. With no "exposure",
# the change is warned of, naming inputs[5] and the count; with "exposure":
# "exif" those two are divided by 60/125 = 0.48, the maps byte for byte
# those of "exposure" given as numbers; "exif" with a photo recording
# nothing is refused, naming it
mkdir -p gray8/exif
for f in gray8/jpg/capture_*.jpg; do
    b=$(basename "$f")
    t=0.0166667
    case $b in capture_05.jpg | capture_07.jpg) t=0.008 ;; esac
    python3 "$SRCDIR/tests/make_exif.py" "$f" "gray8/exif/$b" $t 8 100 || fail "make_exif $b"
done
sed 's|"jpg/capture_%02d.jpg"|"exif/capture_%02d.jpg"|; s|"folder":[[:space:]]*"[^"]*"|"folder": "maps_exif"|' \
    gray8/fit_jpg_srgb.json >gray8/fit_exif.json
"$SVBRDF" fit --quiet --out gray8/maps_exif_none gray8/fit_exif.json >/dev/null 2>exif_err.txt || fail "fit gray8 (exif)"
grep -q "inputs\[5\] 'gray8/exif/capture_05.jpg' was shot at 1/125 s, f/8, ISO 100 and inputs\[0\] at 1/60 s, f/8, ISO 100 (0.48 times the light; 2 of the 12 photos differ" \
    exif_err.txt && pass "EXIF exposures that differ are warned of" || fail "EXIF exposures: $(cat exif_err.txt)"
sed 's|"transfer"|"exposure": "exif", "transfer"|' gray8/fit_exif.json >gray8/fit_exif_on.json
sed 's|"transfer"|"exposure": [1, 1, 1, 1, 1, 0.48, 1, 0.48, 1, 1, 1, 1], "transfer"|' gray8/fit_exif.json \
    >gray8/fit_exif_num.json
run_ok "fit with exposure exif" "$SVBRDF" fit --quiet --out gray8/maps_exif_on gray8/fit_exif_on.json
[ ! -s err.txt ] && pass "exposure exif: no warning" || fail "exposure exif warned: $(cat err.txt)"
run_ok "fit with exposure as numbers" "$SVBRDF" fit --quiet --out gray8/maps_exif_num gray8/fit_exif_num.json
same_maps gray8/maps_exif_num gray8/maps_exif_on "exposure \"exif\" (60/125 on inputs[5] and [7])"
cmp -s gray8/maps_exif_none/kd.exr gray8/maps_exif_on/kd.exr && fail "exposure exif changed nothing" ||
    pass "exposure exif changes the fit"
cp gray8/jpg/capture_03.jpg gray8/exif/capture_03.jpg
expect_error "exposure exif, a photo without EXIF" gray8/maps_exif_bad \
    "exposure \"exif\": inputs[3] 'gray8/exif/capture_03.jpg' records no exposure settings" \
    "$SVBRDF" fit --quiet --out gray8/maps_exif_bad gray8/fit_exif_on.json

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
# TIFF layouts OpenCV cannot write, from the TIFF 6.0 specification
# (tests/make_tiff.py, each holding the PNG's codes exactly). Little- and
# big-endian interleaved 16-bit, strips of 5 rows and one strip, 16-bit
# gray and 8-bit white-at-zero fit to the PNGs' maps in every build.
mt="$SRCDIR/tests/make_tiff.py"
stripes_converted tiffle 3 16 tif "little-endian TIFF in strips (make_tiff.py)" python3 "$mt" le
stripes_converted tiffbe 3 16 tif "big-endian TIFF in one strip (make_tiff.py)" python3 "$mt" be
stripes_converted gray16 1 16 tif "16-bit gray TIFF (make_tiff.py)" python3 "$mt" le
stripes_converted wiz8 1 8 tif "8-bit white-at-zero TIFF (make_tiff.py)" python3 "$mt" white_is_zero
stripes_converted tiffbig 3 16 tif "BigTIFF (make_tiff.py)" python3 "$mt" bigtiff
# a TIFF's EXIF directory (a raw converter keeps it): inputs[2] at ISO 200,
# the others at ISO 100: "exposure": "exif" halves it, as [.., 2, ..] does
mkdir -p tiffle/exif
for f in tiffle/tif/capture_*.tif; do
    b=$(basename "$f")
    iso=100
    [ "$b" = capture_02.tif ] && iso=200
    python3 "$SRCDIR/tests/make_exif.py" "$f" "tiffle/exif/$b" 0.0166667 8 $iso || fail "make_exif $b"
done
sed 's|"tif/capture_%02d.tif"|"exif/capture_%02d.tif"|; s|"folder":[[:space:]]*"[^"]*"|"folder": "maps_exif"|; s|"transfer"|"exposure": "exif", "transfer"|' \
    tiffle/fit_tif.json >tiffle/fit_exif.json
sed 's|"exposure": "exif"|"exposure": [1, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1]|; s|"maps_exif"|"maps_exif_num"|' \
    tiffle/fit_exif.json >tiffle/fit_exif_num.json
grep -q '"exposure": "exif"' tiffle/fit_exif.json || fail "tiffle/fit_exif.json not made"
run_ok "fit a TIFF capture, exposure exif" "$SVBRDF" fit --quiet tiffle/fit_exif.json
run_ok "fit a TIFF capture, exposure as numbers" "$SVBRDF" fit --quiet tiffle/fit_exif_num.json
same_maps tiffle/maps_exif tiffle/maps_exif_num "TIFF EXIF exposure (ISO 200 against 100 on inputs[2])"
# TIFFs holding two photographs: the first page is read, and one warning
# names the first such file and the count; a thumbnail chained after the image (marked
# reduced-resolution, as cameras add them) is no second photograph and is
# not warned of; a file whose first image is such a preview (as a DNG
# begins) is refused before any work (src/tiffhead.c, read in every build).
stripes_converted tiffpages 3 16 tif "two-page TIFF, its first page (make_tiff.py)" python3 "$mt" two_pages
"$SVBRDF" fit --quiet --out tiffpages/maps_w tiffpages/fit_tif.json 2>pages_err.txt || fail "fit tiffpages"
n=$(grep -c "holds 2 images (pages); only the first is read" pages_err.txt)
[ "$n" -eq 1 ] && grep -q "inputs\[0\] 'tiffpages/tif/capture_00.tif' holds 2 images (pages); only the first is read (a capture takes one photograph a file, or the pages of one file as {\"stack\": FILE}; 12 of the 12 inputs hold more than one)" pages_err.txt &&
    pass "two-page TIFFs: one warning, naming the first and the count" || fail "two-page TIFFs: $n warnings: $(cat pages_err.txt)"
stripes_converted tiffthumb 3 16 tif "TIFF with a thumbnail after it (make_tiff.py)" python3 "$mt" thumbnail_after
"$SVBRDF" fit --quiet --out tiffthumb/maps_w tiffthumb/fit_tif.json 2>thumb_err.txt || fail "fit tiffthumb"
[ ! -s thumb_err.txt ] && pass "TIFF with a thumbnail after it: no warning" ||
    fail "TIFF with a thumbnail after it: $(head -1 thumb_err.txt)"
mkdir -p tiffpages/preview
for f in tiffpages/capture_*.png; do
    python3 "$mt" preview_first "$f" "tiffpages/preview/$(basename "$f" .png).tif" || fail "make_tiff preview_first $f"
done
fit_json_for tiffpages preview tif
expect_error "TIFF beginning with a preview" tiffpages/maps_preview \
    "capture_00.tif': its first image is a reduced-resolution preview (NewSubfileType 1)" \
    "$SVBRDF" fit --quiet tiffpages/fit_preview.json
# a camera's raw mosaic (PhotometricInterpretation 32803), which OpenCV
# refuses as "not an image", is refused naming what it is
python3 "$mt" cfa gray16/capture_00.png cfa.tif || fail "make_tiff cfa"
expect_error "raw mosaic TIFF" none "cfa.tif': a camera's raw data (PhotometricInterpretation 32803, a colour filter array mosaic)" \
    "$TOOLS/image_rows" cfa.tif
# a file OpenCV refuses says why in the refusal: OpenCV 4.6 prints its
# reason on std::cerr ("imread_('bad.bmp'): can't read header: ...") and
# hands back nothing, so the reason is taken from there, not left as a
# line of its own before a message without it
{ printf 'BM'; head -c 60 /dev/zero; } >bad.bmp
expect_error "a BMP whose header is cut" none "'bad.bmp': not an image that OpenCV can read (OpenCV: " \
    "$TOOLS/image_rows" bad.bmp
grep -q "imread_(" "$work/err.txt" && fail "OpenCV's own line printed beside the refusal: $(cat "$work/err.txt")" ||
    pass "OpenCV's reason inside the refusal, no line of its own"
if "$SVBRDF" --version | grep -q "TIFF streamed (libtiff)"; then
    # Through libtiff the layouts OpenCV 4.6 gets wrong are read right:
    # 16-bit planes (strips and tiles), tiles partly outside the image,
    # gray with alpha, 16-bit white at zero. A palette, which libtiff's
    # reader leaves to OpenCV, still reads (its gray ramp as RGB).
    stripes_converted planar16 3 16 tif "16-bit planar TIFF (make_tiff.py)" python3 "$mt" planar
    stripes_converted tiled16 3 16 tif "16-bit tiled TIFF (make_tiff.py)" python3 "$mt" tiled
    stripes_converted ptiled8 3 8 tif "8-bit tiled planar TIFF (make_tiff.py)" python3 "$mt" planar_tiled
    stripes_converted gray16a 1 16 tif "16-bit gray TIFF with alpha (make_tiff.py)" python3 "$mt" gray_alpha
    stripes_converted wiz16 1 16 tif "16-bit white-at-zero TIFF (make_tiff.py)" python3 "$mt" white_is_zero
    # a fourth sample marked unspecified data (ExtraSamples 0) is skipped,
    # not taken as alpha (which would mask every pixel: it is 0)
    stripes_converted tiffx 3 16 tif "RGB TIFF with an unspecified extra sample (make_tiff.py)" \
        python3 "$mt" unspecified_extra
    # BigTIFF streamed too: a strip of 5 rows held (and its decoded copy),
    # where a whole decode holds 16 rows of 24 RGB 16-bit pixels
    held=$("$TOOLS/image_rows" --whole-bytes tiffbig/tif/capture_00.tif)
    [ "$held" = $((2 * 5 * 24 * 3 * 2)) ] && pass "BigTIFF streamed: $held bytes held (the image: 2304)" ||
        fail "BigTIFF streamed: $held bytes held, expected 1440 (the image: 2304)"
    # a TIFF whose strips end early: the run stops at the strip, naming the file
    f=tiffle/tif/capture_03.tif
    head -c $(($(wc -c <$f) * 6 / 10)) $f >cut.tif && mv cut.tif $f
    expect_error "truncated TIFF" tiffle/maps_cut "inputs[3]: 'tiffle/tif/capture_03.tif': cannot decode strip" \
        "$SVBRDF" fit --quiet --out tiffle/maps_cut tiffle/fit_tif.json
    # a tile 771751952 rows long on a 3 x 4 image (found by make fuzz: its
    # band was allocated as declared): refused as damaged, before any
    # allocation
    expect_error "TIFF with absurd tiles" none "damaged TIFF (16x771751952 tiles on a 3x4 image)" \
        "$TOOLS/image_rows" "$SRCDIR/tests/regressions/image-tiff-huge-tile.tif"
    python3 "$mt" palette wiz8/capture_00.png palette.tif || fail "make_tiff palette"
    "$TOOLS/image_rows" wiz8/capture_00.png >gray_rows.txt && "$TOOLS/image_rows" palette.tif >palette_rows.txt &&
        python3 - gray_rows.txt palette_rows.txt <<'PY' && pass "palette TIFF through OpenCV: the gray ramp as RGB" ||
import sys
g, p = (open(f).read().split('\n') for f in sys.argv[1:])
w, h, c, b = g[0].split()
assert p[0].split() == [w, h, '3', b], p[0]
for gl, pl in zip(g[1:], p[1:]):
    gv, pv = gl.split('|')[0].split(), pl.split('|')[0].split()
    assert pv == [v for v in gv for _ in range(3)], (gl, pl)
PY
        fail "palette TIFF through OpenCV"
else
    # Without libtiff (--without-libtiff), OpenCV reads every TIFF: the
    # layouts it would read wrong without a word (a gray image with alpha
    # comes back as 8-bit gray, its alpha dropped; 16-bit planes are misread
    # as interleaved; 16-bit white at zero comes back as its negative) are
    # refused by name before any work (src/tiffhead.c).
    stripes_converted planar8 3 8 tif "8-bit planar TIFF (make_tiff.py)" python3 "$mt" planar
    # refused_layout CAPTURE LAYOUT MESSAGE: CAPTURE's PNGs as LAYOUT, fitted
    refused_layout() {
        mkdir -p $1/$2
        for f in $1/capture_*.png; do
            python3 "$mt" $2 "$f" "$1/$2/$(basename "$f" .png).tif" || fail "make_tiff $2 $f"
        done
        fit_json_for $1 $2 tif
        expect_error "$1 as $2 refused" $1/maps_$2 "capture_00.tif': $3" "$SVBRDF" fit --quiet $1/fit_$2.json
    }
    refused_layout tiffle planar "a 16-bit TIFF with each channel in a plane of its own"
    refused_layout gray16 gray_alpha "a gray TIFF with alpha (2 samples a pixel)"
    refused_layout wiz8 gray_alpha "a gray TIFF with alpha (2 samples a pixel)"
    refused_layout gray16 white_is_zero "a 16-bit TIFF with white at zero"
    refused_layout tiffle unspecified_extra "an RGB TIFF whose fourth sample is unspecified data (ExtraSamples 0)"
fi

# a mask image with alpha through OpenCV (a TIFF cut-out): white everywhere,
# its first column transparent, so background there and nowhere else
white_png white.png
"$TOOLS/cv_convert" white.png cutout.tif cutout || fail "cv_convert cutout"
cutout_fits rgb16 cutout.tif TIFF
finish
