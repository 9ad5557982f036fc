#!/usr/bin/env python3
"""png_compare.py A.png B.png MAX_CODES: two 16-bit PNGs (non-interlaced,
gray or RGB, read with tests/pngread.py) must have the same size and differ
by at most MAX_CODES in every sample; prints the worst difference."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402

(wa, ha, _, _, a), (wb, hb, _, _, b) = read(sys.argv[1]), read(sys.argv[2])
if (wa, ha) != (wb, hb):
    print(f'sizes differ: {wa}x{ha} and {wb}x{hb}')
    sys.exit(1)
worst = max(abs(p - q) for ra, rb in zip(a, b) for p, q in zip(ra, rb))
print(f'{sys.argv[1]} vs {sys.argv[2]}: worst difference {worst} codes (need <= {sys.argv[3]})')
sys.exit(0 if worst <= int(sys.argv[3]) else 1)
