#!/usr/bin/env python3
"""report_fits.py REPORT.html: how far the fits that `svbrdf report
--capture` embedded in REPORT.html lie from the samples they go with, over
every chosen pixel and ring, relative to the ring's brightest sample:
prints "FIT CURVE", the worst of each sample's own "fit" and the worst of
the ring's curve at the sample's azimuth (where it has a point there).
Masked samples (null) are left out."""
import json
import sys

html = open(sys.argv[1]).read()
start = html.index('const DATA = ') + len('const DATA = ')
data, _ = json.JSONDecoder().raw_decode(html[start:].replace('<\\/', '</'))
worst = curve = 0.0
for p in data['pixels']:
    for ring in p['rings']:
        top = max(v for s in ring['samples'] for v in s['v'] if v is not None)
        pts = {round(q['phi_deg']) % 360: q['v'] for q in ring['curve']}
        for s in ring['samples']:
            for c, v in enumerate(s['v']):
                if v is None:
                    continue
                worst = max(worst, abs(s['fit'][c] - v) / top)
                at = round(s['phi_deg']) % 360
                if at in pts:
                    curve = max(curve, abs(pts[at][c] - v) / top)
print(worst, curve)
