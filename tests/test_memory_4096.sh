#!/bin/sh
# Memory at 4096 x 4096 (issue 4): a 16.7-megapixel capture (N = 8, 8-bit
# gray) fitted with memory_limit_mb 300 streams in bands and its peak
# resident memory (getrusage, as `svbrdf fit` reports it) stays under the
# limit plus 10%.  A mask image leaves all but a 16-row stripe as
# background, so that the kernels have little to do and the test stays
# short: the bands, readers, writers and maps are those of the whole image.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "stripes", "width": 4096, "height": 4096, "channels": 1, "bit_depth": 8,
 "rings": [{"theta_i": 45, "n": 8}], "tile": {"rows": 256}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth 4096 x 4096" "$SVBRDF" synth --quiet s.json
python3 - <<'PY' || fail "write the mask"
import struct, zlib
w = h = 4096
def chunk(t, d):
    return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
z = zlib.compressobj()
body = b''
for y in range(h):
    body += z.compress(b'\x00' + (b'\xff' if 2000 <= y < 2016 else b'\x00') * w)
body += z.flush()
open('c/mask.png', 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 0, 0, 0, 0)) +
                               chunk(b'IDAT', body) + chunk(b'IEND', b''))
PY
python3 -c "
import json; c = json.load(open('c/fit.json'))
c.update(mask='mask.png', memory_limit_mb=300, output={'folder': 'maps', 'formats': ['png']})
json.dump(c, open('c/m.json', 'w'))
c.update(roi={'x': 0, 'y': 2000, 'width': 64, 'height': 16}, output={'folder': 'warm', 'formats': ['png']})
json.dump(c, open('c/warm.json', 'w'))" || fail "config"
# the kernels compiled once beforehand (LLVM's peak is the compiler's, not the run's)
run_ok "warm the kernel cache" "$SVBRDF" fit --estimate-only c/warm.json
run_ok "fit 4096 x 4096 with memory_limit_mb 300" "$SVBRDF" fit --estimate-only c/m.json
grep -E "row bands|peak memory|pixels in" err.txt
peak=$(sed -n 's/^fit: peak memory \([0-9]*\) MiB.*/\1/p' err.txt)
if "$SVBRDF" --version | grep -q Sanitizer; then
    echo "sanitizer build: peak $peak MiB not held to the limit (ASan's own memory)"
else
    [ -n "$peak" ] && [ "$peak" -le 330 ] && pass "peak $peak MiB <= 300 MiB + 10%" ||
        fail "peak '$peak' MiB over 300 MiB + 10%"
fi
rows=$(sed -n 's/.*, \([0-9]*\)-row bands.*/\1/p' err.txt)
[ -n "$rows" ] && [ "$rows" -lt 4096 ] && pass "streamed in $rows-row bands" || fail "not banded ($rows)"
[ -f c/maps/maps.json ] && pass "maps written" || fail "no maps"
finish
