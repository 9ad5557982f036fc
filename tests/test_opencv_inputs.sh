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

for v in rgb16:3:16 gray8:1:8; do
    name=${v%%:*}; rest=${v#*:}; ch=${rest%%:*}; bits=${rest#*:}
    cat >$name.json <<JSON
{"scene": "stripes", "width": 24, "height": 16, "channels": $ch, "bit_depth": $bits,
 "noise": {"relative": 0.01}, "rings": [{"theta_i": 45, "n": 12}], "output": {"folder": "$name"}}
JSON
    run_ok "synth $name" "$SVBRDF" synth --quiet $name.json
    mkdir -p $name/tif
    for f in $name/capture_*.png; do
        "$TOOLS/cv_convert" "$f" "$name/tif/$(basename "$f" .png).tif" || fail "cv_convert $f"
    done
    sed "s|capture_%02d.png|tif/capture_%02d.tif|; s|\"folder\":[[:space:]]*\"maps\"|\"folder\": \"maps_tif\"|" \
        $name/fit.json >$name/fit_tif.json
    run_ok "fit $name (PNG)" "$SVBRDF" fit --quiet $name/fit.json
    run_ok "fit $name (TIFF through OpenCV)" "$SVBRDF" fit --quiet $name/fit_tif.json
    same=1
    for f in $name/maps/*.exr $name/maps/*.png; do
        cmp -s "$f" "$name/maps_tif/$(basename "$f")" || { same=0; echo "   differs: $(basename "$f")"; }
    done
    [ $same -eq 1 ] && pass "$name: TIFF maps identical to PNG maps" || fail "$name: maps differ"
done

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
