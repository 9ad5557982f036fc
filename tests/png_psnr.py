#!/usr/bin/env python3
"""png_psnr.py SHOT.png REFERENCE.png MIN_DB: the PSNR of SHOT against
REFERENCE over their R, G, B samples (alpha ignored), each scaled to [0, 1]
by its own bit depth, so an 8-bit screenshot compares with a 16-bit render;
the sizes must agree.  Prints it; exit 1 when below MIN_DB."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402

(wa, ha, ca, ba, a), (wb, hb, cb, bb, b) = read(sys.argv[1]), read(sys.argv[2])
if (wa, ha) != (wb, hb):
    print(f'sizes differ: {wa}x{ha} and {wb}x{hb}')
    sys.exit(1)
sa, sb = (1 << ba) - 1, (1 << bb) - 1
se, n = 0.0, 0
for ra, rb in zip(a, b):
    for x in range(wa):
        for c in range(3):
            va = ra[x * ca + min(c, ca - 1)] / sa
            vb = rb[x * cb + min(c, cb - 1)] / sb
            se += (va - vb) ** 2
            n += 1
mse = se / n
psnr = float('inf') if mse == 0 else 10 * math.log10(1 / mse)
print(f'{sys.argv[1]} vs {sys.argv[2]}: PSNR {psnr:.2f} dB (need >= {sys.argv[3]})')
sys.exit(0 if psnr >= float(sys.argv[3]) else 1)
