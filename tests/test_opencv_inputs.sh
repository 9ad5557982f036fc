#!/bin/sh
# Inputs that only OpenCV reads (docs/inputs.md, "Other formats"): the same
# capture re-encoded as TIFF by OpenCV alone (tests/cv_convert), 16-bit RGB
# and 8-bit gray, fits to maps identical, byte for byte, to those of the PNG
# originals (read by the engine's own libpng reader). The stripes scene has
# three colours, so a red-blue exchange in the reader (OpenCV hands out BGR)
# changes kd and ks and shows. Float samples and an alpha channel are
# refused by name. Skipped in a build without OpenCV.
. "$SRCDIR/tests/lib.sh"

if [ ! -x "$TOOLS/cv_convert" ]; then
    echo "SKIP: built without OpenCV (tests/cv_convert not built)"
    exit 77
fi

stripes_converted rgb16 3 16 tif "TIFF through OpenCV" "$TOOLS/cv_convert"
stripes_converted gray8 1 8 tif "TIFF through OpenCV" "$TOOLS/cv_convert"

for mode in float alpha; do
    mkdir -p $mode
    for f in rgb16/capture_*.png; do
        "$TOOLS/cv_convert" "$f" "$mode/$(basename "$f" .png).tif" $mode || fail "cv_convert $f $mode"
    done
    sed "s|capture_%02d.png|../$mode/capture_%02d.tif|" rgb16/fit.json >rgb16/fit_$mode.json
done
expect_error "float TIFF" rgb16/maps_float "float samples are not supported: use 8- or 16-bit integer images" \
    "$SVBRDF" fit --quiet --out rgb16/maps_float rgb16/fit_float.json
expect_error "TIFF with alpha" rgb16/maps_alpha "4 channels (alpha?): captures must be gray or RGB" \
    "$SVBRDF" fit --quiet --out rgb16/maps_alpha rgb16/fit_alpha.json
finish
