#!/usr/bin/env python3
"""report_data.py REPORT.html CAPTURE_PNG_PATTERN N: checks the data that
`svbrdf report --capture` embedded in REPORT.html against the capture itself
(16-bit linear PNGs, read with tests/pngread.py):
  - each chosen pixel's measured samples are the photographs' values at its
    column and row (value = code / 65535), image by image;
  - the fitted curve, sampled every 2 degrees, passes through the samples at
    their azimuths (noise-free capture: within 1% of the pixel's brightest
    sample, worst over the pixels printed), where the ring's lights stand at
    its theta_i; and each sample's "fit", the model at its own light, does
    too, where the ring gives each light's elevation (the curve, at the
    ring's theta_i, then does not: how far off it is, is printed);
  - the viewer's planes (32-bit floats) decode to the pixel's parameters.
Exit 1 on any mismatch."""
import base64
import json
import os
import struct
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402

html = open(sys.argv[1]).read()
start = html.index('const DATA = ') + len('const DATA = ')
data, _ = json.JSONDecoder().raw_decode(html[start:].replace('<\\/', '</'))
images = [read(sys.argv[2] % k) for k in range(int(sys.argv[3]))]
fails = 0
worst_sample = worst_curve = worst_fit = curve_off = 0.0
for p in data['pixels']:
    x, y = p['x'], p['y']
    ring = p['rings'][0]
    if len(ring['samples']) != len(images):
        print(f'FAIL: pixel ({x}, {y}): {len(ring["samples"])} samples, {len(images)} images')
        sys.exit(1)
    top = max(max(v for v in s['v'] if v is not None) for s in ring['samples'])
    curve = {round(q['phi_deg']) % 360: q['v'] for q in ring['curve']}
    for k, s in enumerate(ring['samples']):
        w, h, ch, bits, rows = images[k]
        for c in range(ch):
            truth = rows[y][x * ch + c] / 65535
            worst_sample = max(worst_sample, abs(s['v'][c] - truth))
            at = round(s['phi_deg']) % 360
            worst_fit = max(worst_fit, abs(s['fit'][c] - s['v'][c]) / top)
            if at in curve:
                off = abs(curve[at][c] - s['v'][c]) / top
                if ring['own_elevations']:
                    curve_off = max(curve_off, off)
                else:
                    worst_curve = max(worst_curve, off)
            else:
                print(f'FAIL: no curve point at {at} degrees')
                fails += 1
    i = (y // data['step']) * data['view_width'] + x // data['step']
    raw = base64.b64decode(data['planes']['alpha_x']['data'])
    ax = struct.unpack_from('<f', raw, 4 * i)[0]
    if abs(ax - p['alpha_x']) > 1e-6 * abs(p['alpha_x']):
        print(f'FAIL: pixel ({x}, {y}): plane alpha_x {ax} vs {p["alpha_x"]}')
        fails += 1
print(f'{len(data["pixels"])} pixels: samples within {worst_sample:.2g} of the photographs, '
      f'fitted curve within {100 * worst_curve:.3g}% and the fit at each light within '
      f'{100 * worst_fit:.3g}% of the samples (need 1e-6, 1%, 1%)' +
      (f'; the curve at the ring\'s theta_i up to {100 * curve_off:.3g}% off lights at their own' if curve_off else ''))
if worst_sample > 1e-6 or worst_curve > 0.01 or worst_fit > 0.01:
    fails += 1
sys.exit(1 if fails else 0)
