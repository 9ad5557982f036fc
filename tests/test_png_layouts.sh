#!/bin/sh
# PNG layouts besides plain gray/RGB (docs/inputs.md): palettes (with a tRNS
# table), gray of 1, 2 and 4 bits, tRNS colour keys and Adam7 interlacing
# are read as the PNG specification says. tests/make_png_layouts.py encodes
# each from its own pixels (zlib alone) and writes what the reader must
# hand out; tests/image_rows prints what src/imgread.c hands out (codes and
# opacity). Then whole captures: the same images interlaced fit to maps
# identical, byte for byte, to the plain ones'; a 1-bit mask marks its 0
# pixels background; an sRGB or gAMA chunk at odds with `transfer` is
# warned of, and nothing is warned where they agree.
. "$SRCDIR/tests/lib.sh"

mkdir -p layouts
python3 "$SRCDIR/tests/make_png_layouts.py" layouts || fail "make_png_layouts.py"
for e in layouts/*.expect; do
    n=$(basename "$e" .expect)
    if "$TOOLS/image_rows" "layouts/$n.png" >"layouts/$n.got" 2>err.txt && cmp -s "layouts/$n.got" "$e"; then
        pass "$n: codes and opacity as encoded"
    else
        fail "$n: read differs from what was encoded ($(head -c 200 err.txt))"
        diff "layouts/$n.got" "$e" | head -4
    fi
done
[ "$(ls layouts/*.expect | wc -l)" -eq 9 ] && pass "nine layouts checked" || fail "layouts missing"

interlace() { python3 "$SRCDIR/tests/make_png_layouts.py" --interlace "$@"; }
stripes_converted adam16 3 16 png "interlaced 16-bit RGB" interlace
stripes_converted adam8 1 8 png "interlaced 8-bit gray" interlace
python3 - adam16/png/capture_00.png <<'PY' && pass "the converted images are interlaced" || fail "not interlaced"
import struct, sys
d = open(sys.argv[1], 'rb').read()
sys.exit(0 if d[12:16] == b'IHDR' and d[28] == 1 else 1)
PY

# a 1-bit mask (an editor's bitmap): its 0 pixels, the left third, background
python3 - <<'PY' || fail "write the 1-bit mask"
import os, sys
sys.path.insert(0, os.path.join(os.environ['SRCDIR'], 'tests'))
from make_png_layouts import png
w, h = 24, 16
open('adam16/mask1.png', 'wb').write(png(w, h, 1, 0, [[(0 if x < 8 else 1,) for x in range(w)] for y in range(h)]))
PY
sed 's/^{/{"mask": "mask1.png",/; s/"folder":[[:space:]]*"maps"/"folder": "masked"/' adam16/fit.json >adam16/masked.json
run_ok "fit with a 1-bit mask" "$SVBRDF" fit --quiet adam16/masked.json
"$TOOLS/flagfrac" adam16/masked/flags.exr 0 8 8 --min 1 && pass "1-bit mask: 0 is background" ||
    fail "1-bit mask: 0 is background"
"$TOOLS/flagfrac" adam16/masked/flags.exr 8 24 8 --max 0 && pass "1-bit mask: 1 is fitted" ||
    fail "1-bit mask: 1 is fitted"

# chunks naming an encoding (sRGB; gAMA 1/2.2 or 1) at odds with transfer
tag() { # CHUNK-SPEC FOLDER: adam16's images with a chunk after IHDR
    mkdir -p adam16/$2
    for f in adam16/capture_*.png; do
        python3 - "$1" "$f" "adam16/$2/$(basename "$f")" <<'PY' || fail "tag $f"
import struct, sys, zlib
spec, src, dst = sys.argv[1:]
kind, data = (b'sRGB', b'\x00') if spec == 'srgb' else (b'gAMA', struct.pack('>I', int(spec)))
d = open(src, 'rb').read()
c = struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
open(dst, 'wb').write(d[:33] + c + d[33:])   # signature 8, IHDR 25
PY
    done
}
tag srgb srgb
tag 45455 gamma22
tag 100000 gamma1
warned() { # LABEL FOLDER TRANSFER WANT(yes|no) TEXT
    sed "s|capture_%02d.png|$2/capture_%02d.png|; s|\"folder\":[[:space:]]*\"maps\"|\"folder\": \"maps_$2_$3\"|" \
        adam16/fit.json | sed "s/\"transfer\":[[:space:]]*\"linear\"/\"transfer\": \"$3\"/" >adam16/fit_$2_$3.json
    run_ok "fit $1" "$SVBRDF" fit --quiet adam16/fit_$2_$3.json
    if grep -q "$5" err.txt; then got=yes; else got=no; fi
    [ "$got" = "$4" ] && pass "$1: warned $4" || { fail "$1: warned $got, want $4"; cat err.txt; }
}
warned "sRGB chunk, transfer linear" srgb linear yes "says its codes are sRGB-encoded (its sRGB chunk), but transfer is \"linear\""
warned "sRGB chunk, transfer srgb" srgb srgb no "says its codes"
warned "gAMA 0.45455, transfer linear" gamma22 linear yes "sRGB-encoded (its gAMA chunk, 0.45455)"
warned "gAMA 1, transfer srgb" gamma1 srgb yes "says its codes are linear (its gAMA chunk, 1.00000), but transfer is \"srgb\""
warned "gAMA 1, transfer linear" gamma1 linear no "says its codes"
warned "no chunk, transfer srgb" png srgb no "says its codes"
finish
