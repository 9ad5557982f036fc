#!/bin/sh
# The mask image (issue 4, issue 7): pixels where it is 0 are background,
# not fitted, flagged `background` (bit 8) with every value 0 and finite;
# the others are fitted as without a mask; so are the transparent pixels of
# a mask with an alpha channel; a mask of the wrong size stops
# the run before any work with a message naming it.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "uniform", "width": 48, "height": 32, "rings": [{"theta_i": 45, "n": 8}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
python3 - <<'PY' || fail "write the masks"
import struct, zlib
def chunk(t, d):
    return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
def gray(path, w, h, value):
    rows = b''.join(b'\x00' + bytes(value(x, y) for x in range(w)) for y in range(h))
    open(path, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 0, 0, 0, 0)) +
                           chunk(b'IDAT', zlib.compress(rows)) + chunk(b'IEND', b''))
gray('c/half.png', 48, 32, lambda x, y: 0 if x < 16 else 255)   # left third background
gray('c/small.png', 40, 32, lambda x, y: 255)
# an editor's cut-out: gray and alpha, white everywhere, the left third
# transparent (alpha 0)
rows = b''.join(b'\x00' + b''.join(bytes((255, 0 if x < 16 else 255)) for x in range(48)) for y in range(32))
open('c/cutout.png', 'wb').write(b'\x89PNG\r\n\x1a\n' +
                                 chunk(b'IHDR', struct.pack('>IIBBBBB', 48, 32, 8, 4, 0, 0, 0)) +
                                 chunk(b'IDAT', zlib.compress(rows)) + chunk(b'IEND', b''))
PY
sed 's/^{/{"mask": "half.png",/; s/"folder":[[:space:]]*"maps"/"folder": "masked"/' c/fit.json >c/masked.json
sed 's/^{/{"mask": "small.png",/; s/"folder":[[:space:]]*"maps"/"folder": "bad"/' c/fit.json >c/bad.json
run_ok "fit with a mask" "$SVBRDF" fit c/masked.json
grep "flagged" err.txt
"$TOOLS/flagfrac" c/masked/flags.exr 0 16 8 --min 1 && pass "background flagged" || fail "background flagged"
"$TOOLS/flagfrac" c/masked/flags.exr 16 48 8 --max 0 && pass "material not flagged" || fail "material not flagged"
"$TOOLS/flagfrac" c/masked/flags.exr 16 48 2 --max 0 && pass "material fitted (not no_signal)" ||
    fail "material fitted"
"$TOOLS/nanscan" c/masked && pass "every value finite" || fail "a map holds NaN or infinity"
# a mask with alpha: where it is transparent, background, whatever its gray
sed 's/^{/{"mask": "cutout.png",/; s/"folder":[[:space:]]*"maps"/"folder": "cut"/' c/fit.json >c/cut.json
run_ok "fit with a cut-out mask (gray and alpha)" "$SVBRDF" fit c/cut.json
"$TOOLS/flagfrac" c/cut/flags.exr 0 16 8 --min 1 && pass "transparent: background" || fail "transparent: background"
"$TOOLS/flagfrac" c/cut/flags.exr 16 48 8 --max 0 && pass "opaque: fitted" || fail "opaque: fitted"
expect_error "a mask of the wrong size" c/bad "mask: '" "$SVBRDF" fit c/bad.json
grep -q "small.png' is 40x32, the inputs are 48x32" err.txt && pass "the message names the sizes" ||
    fail "the message names the sizes"
finish
