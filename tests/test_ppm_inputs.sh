#!/bin/sh
# Camera-style inputs: the same capture as 16-bit PPM (RGB) and as 8-bit
# PGM (gray) streamed by the PPM reader fits to maps identical, byte for
# byte, to the PNG originals'; a truncated PPM, an unsupported maxval and a
# header wider than any reader accepts are refused by name. PAM (P7), with
# and without alpha, likewise (below).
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
# PAM (P7), read by the same reader (OpenCV 4.6 handed RGB PAMs out in RGB
# order, so the colours came out exchanged): written from pam(5) by
# tests/make_pam.py, 16-bit RGB and 8-bit gray PAMs fit to the PNGs' maps,
# with opaque alpha too; a transparent first column (RGB and gray with
# alpha) is masked there and nowhere else; tuple types that are no
# photograph's, or contradict the depth, are refused by name.
mp="$SRCDIR/tests/make_pam.py"
stripes_converted pam16 3 16 pam "16-bit RGB PAM" python3 "$mp"
stripes_converted pam8 1 8 pam "8-bit GRAYSCALE PAM" python3 "$mp"
stripes_converted pama 3 16 pam "16-bit RGB_ALPHA PAM, opaque" python3 "$mp" --alpha opaque
stripes_converted pamn 3 8 pam "8-bit RGB PAM without TUPLTYPE" python3 "$mp" --tuple none
# pam_hole NAME DESC: NAME's PNGs with alpha 0 in column 0, fitted
pam_hole() {
    mkdir -p $1/hole
    for f in $1/capture_*.png; do
        python3 "$mp" --alpha hole "$f" $1/hole/$(basename "$f" .png).pam || fail "make_pam $f"
    done
    fit_json_for $1 hole pam
    run_ok "fit $2 with a transparent column" "$SVBRDF" fit --quiet $1/fit_hole.json
    "$TOOLS/flagfrac" $1/maps_hole/flags.exr 0 1 0 --min 1 && pass "$2: transparent column masked" ||
        fail "$2: transparent column masked"
    "$TOOLS/flagfrac" $1/maps_hole/flags.exr 1 24 0 --max 0 && pass "$2: opaque columns not masked" ||
        fail "$2: opaque columns not masked"
}
pam_hole pam16 "RGB_ALPHA PAM"
pam_hole pam8 "GRAYSCALE_ALPHA PAM"
# pam_refused NAME TUPLE MESSAGE: NAME's PNGs as PAMs of tuple type TUPLE
pam_refused() {
    mkdir -p $1/t$2
    for f in $1/capture_*.png; do
        python3 "$mp" --tuple $2 "$f" $1/t$2/$(basename "$f" .png).pam || fail "make_pam $f"
    done
    fit_json_for $1 t$2 pam
    expect_error "PAM tuple type $2 refused" $1/maps_t$2 "$3" "$SVBRDF" fit --quiet $1/fit_t$2.json
}
pam_refused pam16 CMYK "capture_00.pam': a PAM of depth 3 with tuple type 'CMYK' is not read"
pam_refused pam8 RGB "capture_00.pam': a PAM of depth 1 with tuple type 'RGB' is not read"
# a PAM mask with alpha: white, its first column transparent, so
# background there and nowhere else
white_png white.png
python3 "$mp" --alpha hole white.png cutout.pam || fail "make_pam cutout"
cutout_fits pam16 cutout.pam PAM
printf 'P7\nWIDTH 4\nHEIGHT 4\nDEPTH 1\nMAXVAL 255\n' >noend.pam
sed 's/odd.pgm/noend.pam/g; s/odd_out/noend_out/' odd.json >noend.json
expect_error "PAM without ENDHDR" noend_out "'noend.pam': damaged PAM header (WIDTH, HEIGHT, DEPTH, MAXVAL and ENDHDR are needed)" \
    "$SVBRDF" fit --quiet noend.json
finish
