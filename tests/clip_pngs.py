#!/usr/bin/env python3
"""clip_pngs.py IN_PATTERN N LEVEL OUT_PATTERN [STEP]: rewrites the N 16-bit
PNGs IN_PATTERN % k as a sensor clipping at LEVEL would have stored them
(every code above LEVEL becomes LEVEL), first keeping only every STEP-th
code (default 1: all; 16: a 12-bit raw scaled into 16 bits, codes rounded
down to multiples of 16).  Prints the fraction of samples at LEVEL.
Read and written with zlib alone (tests/pngread.py, make_png_layouts.py)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_png_layouts import recode  # noqa: E402

src, n, level, dst = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
step = int(sys.argv[5]) if len(sys.argv) > 5 else 1
clipped = total = 0


def clip(px):
    global clipped
    out = tuple(min(level, v // step * step) for v in px)
    clipped += sum(v == level for v in out)
    return out


for k in range(n):
    total += recode(src % k, dst % k, clip)
print(f'{100.0 * clipped / total:.2f}% of the samples at {level}')
