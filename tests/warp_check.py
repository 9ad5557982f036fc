#!/usr/bin/env python3
"""warp_check.py WARPS_JSON TRUTH_WARPS_JSON WIDTH HEIGHT MAX_RMS

Compares the warps `svbrdf align` (or fit) estimated with synth's true ones
(plain Python, no numpy): for every image, where each of the image's four
corners lands under the estimated and under the true warp; prints the RMS
and worst distance in pixels and fails (exit 1) when the RMS over all
images and corners exceeds MAX_RMS."""
import json
import math
import sys


def apply(w, x, y):
    if len(w) == 6:
        w = w + [0.0, 0.0, 1.0]
    d = w[6] * x + w[7] * y + w[8]
    return (w[0] * x + w[1] * y + w[2]) / d, (w[3] * x + w[4] * y + w[5]) / d


def main():
    est = [e['warp'] for e in json.load(open(sys.argv[1]))['images']]
    truth = json.load(open(sys.argv[2]))['warps']
    width, height, max_rms = float(sys.argv[3]), float(sys.argv[4]), float(sys.argv[5])
    corners = [(0, 0), (width, 0), (0, height), (width, height)]
    d2, worst = [], 0.0
    for k, (we, wt) in enumerate(zip(est, truth)):
        for x, y in corners:
            ex, ey = apply(we, x, y)
            tx, ty = apply(wt, x, y)
            d = math.hypot(ex - tx, ey - ty)
            d2.append(d * d)
            worst = max(worst, d)
    rms = math.sqrt(sum(d2) / len(d2))
    print(f'warps of {len(est)} images at the corners: RMS {rms:.4f} px, worst {worst:.4f} px '
          f'(need RMS <= {max_rms})')
    sys.exit(0 if rms <= max_rms else 1)


main()
