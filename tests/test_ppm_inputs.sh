#!/bin/sh
# Camera-style inputs: the same capture as 16-bit PPM (RGB) and as 8-bit
# PGM (gray) streamed by the PPM reader fits to maps identical, byte for
# byte, to the PNG originals'; a truncated PPM and an unsupported maxval are
# refused by name.
. "$SRCDIR/tests/lib.sh"

for v in rgb16:3:16 gray8:1:8; do
    name=${v%%:*}; rest=${v#*:}; ch=${rest%%:*}; bits=${rest#*:}
    cat >$name.json <<JSON
{"scene": "stripes", "width": 24, "height": 16, "channels": $ch, "bit_depth": $bits,
 "noise": {"relative": 0.01}, "rings": [{"theta_i": 45, "n": 12}], "output": {"folder": "$name"}}
JSON
    run_ok "synth $name" "$SVBRDF" synth --quiet $name.json
    mkdir -p $name/ppm
    ext=ppm; [ $ch = 1 ] && ext=pgm
    for f in $name/capture_*.png; do
        "$TOOLS/png2ppm" "$f" "$name/ppm/$(basename "$f" .png).$ext" || fail "png2ppm $f"
    done
    sed "s|capture_%02d.png|ppm/capture_%02d.$ext|; s|\"folder\":[[:space:]]*\"maps\"|\"folder\": \"maps_ppm\"|" \
        $name/fit.json >$name/fit_ppm.json
    run_ok "fit $name (PNG)" "$SVBRDF" fit --quiet $name/fit.json
    run_ok "fit $name (PPM/PGM)" "$SVBRDF" fit --quiet $name/fit_ppm.json
    same=1
    for f in $name/maps/*.exr $name/maps/*.png; do
        cmp -s "$f" "$name/maps_ppm/$(basename "$f")" || same=0
    done
    [ $same -eq 1 ] && pass "$name: PPM/PGM maps identical to PNG maps" || fail "$name: maps differ"
done
head -c 500 rgb16/ppm/capture_03.ppm >rgb16/ppm/cut.ppm
cp rgb16/ppm/cut.ppm rgb16/ppm/capture_03.ppm
expect_error "truncated PPM" rgb16/maps_bad "inputs[3]: 'rgb16/ppm/capture_03.ppm': truncated at row 3 of 16" "$SVBRDF" fit --quiet --out rgb16/maps_bad rgb16/fit_ppm.json
printf 'P5\n4 4\n4095\n' >odd.pgm
head -c 32 /dev/zero >>odd.pgm
cat >odd.json <<'JSON'
{"inputs": ["odd.pgm", "odd.pgm", "odd.pgm", "odd.pgm", "odd.pgm", "odd.pgm", "odd.pgm", "odd.pgm"],
 "rings": [{"theta_i": 45, "n": 8}], "output": {"folder": "odd_out"}}
JSON
expect_error "unsupported maxval" odd_out "maxval 4095 is not supported" "$SVBRDF" fit --quiet odd.json
finish
