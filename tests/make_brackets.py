#!/usr/bin/env python3
"""make_brackets.py IN_PATTERN N FACTOR OUT_PATTERN [OFFSET]: the N 16-bit
PNGs IN_PATTERN % k as a FACTOR times longer exposure would have stored
them (each code times FACTOR, an integer, plus OFFSET (default 0: a
bracket off by OFFSET codes), clipped at 65535), written to
OUT_PATTERN % k.  The originals are then that exposure's bracket at
1 / FACTOR.  Prints how many samples the longer exposure saturates (and the
originals do not) and how many samples there are, then on a line each
image's saturated count.  Read and written with zlib alone
(tests/pngread.py, make_png_layouts.py)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_png_layouts import recode  # noqa: E402

src, n, factor, dst = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
offset = int(sys.argv[5]) if len(sys.argv) > 5 else 0
saturated = [0] * n


def expose(k):
    def longer(px):
        saturated[k] += sum(v * factor + offset >= 65535 and v < 65535 for v in px)
        return tuple(min(65535, v * factor + offset) for v in px)
    return longer


total = sum(recode(src % k, dst % k, expose(k)) for k in range(n))
print(sum(saturated), total)
print(' '.join(map(str, saturated)))
