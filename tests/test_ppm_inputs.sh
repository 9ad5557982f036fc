#!/bin/sh
# Camera-style inputs: the same capture as 16-bit PPM (RGB) and as 8-bit
# PGM (gray) streamed by the PPM reader fits to maps identical, byte for
# byte, to the PNG originals'; a truncated PPM, an unsupported maxval and a
# header wider than any reader accepts are refused by name.
. "$SRCDIR/tests/lib.sh"

stripes_converted rgb16 3 16 ppm "PPM" "$TOOLS/png2ppm"
stripes_converted gray8 1 8 pgm "PGM" "$TOOLS/png2ppm"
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
printf 'P6\n300000 8\n65535\n' >wide.ppm
sed 's/odd.pgm/wide.ppm/g; s/odd_out/wide_out/' odd.json >wide.json
expect_error "too wide" wide_out "'wide.ppm': 300000x8 is larger than this tool reads (262144 a side)" \
    "$SVBRDF" fit --quiet wide.json
finish
