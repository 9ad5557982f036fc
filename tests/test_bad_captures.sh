#!/bin/sh
# Bad capture images (issue 7): each stops `svbrdf fit` with a non-zero exit,
# a message naming the file (inputs[3] and its path) and the problem, and
# no output under a final name.  The broken PNGs come from
# tests/make_bad_png.py; the float ones from `svbrdf synth` (bit_depth 32).
. "$SRCDIR/tests/lib.sh"

cat >cap.json <<'JSON'
{"scene": "uniform", "width": 48, "height": 32, "rings": [{"theta_i": 45, "n": 20}],
 "output": {"folder": "cap", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet cap.json
mkdir -p bad
python3 "$SRCDIR/tests/make_bad_png.py" cap/capture_00.png bad || fail "make_bad_png.py"

bad_case() { # NAME MESSAGE
    cat >"fit_$1.json" <<JSON
{"inputs": [$(inputs_with "bad/$1.png")], "rings": [{"theta_i": 45, "n": 20}], "output": {"folder": "out_$1"}}
JSON
    expect_error "$1" "out_$1" "$2" "$SVBRDF" fit --quiet "fit_$1.json"
}
bad_case interlaced_short "inputs[3]: 'bad/interlaced_short.png': truncated: the interlaced image data end before the last row"
# alpha is read (docs/inputs.md): a pixel not fully opaque is masked, so an
# image transparent everywhere holds nothing to fit
bad_case alpha "inputs[3]: 'bad/alpha.png': every sample is saturated (overexposed, or transparent where the image has alpha)"
bad_case bomb "inputs[3]: 200000x200000, expected 48x32"
bad_case wide "inputs[3]: 'bad/wide.png': 300000x8 is larger than this tool reads (262144 a side)"
bad_case truncated "inputs[3]: 'bad/truncated.png': truncated: the image data end at row"
bad_case crc "inputs[3]: 'bad/crc.png': corrupt at row"
bad_case black "inputs[3]: 'bad/black.png': every sample is at or below the black level"
bad_case saturated "inputs[3]: 'bad/saturated.png': every sample is saturated"

# a capture of bombs alone: the header is believed only row by row (rows
# of 1.2 MB), never allocated whole, and the missing data stops the run
for i in 0 1 2 3 4 5 6 7; do cp bad/bomb.png bad/bomb_$i.png; done
cat >fit_bombs.json <<'JSON'
{"inputs": {"pattern": "bad/bomb_%d.png", "count": 8}, "rings": [{"theta_i": 45, "n": 8}],
 "tile": {"rows": 1}, "output": {"folder": "out_bombs"}}
JSON
expect_error "a capture of bombs" out_bombs "inputs[0]: 'bad/bomb_0.png': truncated: the image data end at row" \
    "$SVBRDF" fit --quiet fit_bombs.json

# float images: a NaN, detected where it is read
cat >f.json <<'JSON'
{"scene": "uniform", "width": 16, "height": 8, "bit_depth": 32, "rings": [{"theta_i": 45, "n": 8}],
 "output": {"folder": "f", "formats": ["exr"]}}
JSON
run_ok "synth float" "$SVBRDF" synth --quiet f.json
python3 - f/capture_02.exr <<'PY' || fail "poison the float image"
import struct, sys
path = sys.argv[1]
data = bytearray(open(path, 'rb').read())
one = struct.pack('<f', 1.0)
# the last float of the file (uncompressed scanlines: the last pixel's last channel)
data[-4:] = struct.pack('<f', float('nan'))
open(path, 'wb').write(bytes(data))
PY
expect_error "NaN in a float image" f/maps "holds NaN at column 15, row 7" "$SVBRDF" fit --quiet f/fit.json
finish
