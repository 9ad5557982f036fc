#!/usr/bin/env python3
"""independent_capture.py: a capture rendered, and the fitted maps read,
the way an outside user would do it, with nothing from the engine.

  render DIR CASE   writes DIR/capture_NN.png (RGB, noise-free; 16-bit
                    linear, or 8-bit sRGB with a black level and clipped
                    highlights, as the case says),
                    DIR/fit.json and DIR/truth.json for CASE (below), by
                    this file's own evaluation of docs/model.md (MODEL.md):
                    the lights' azimuths phi_k = phi0 + sense 2 pi k / N,
                    the BRDF, the Smith masking and the frame, written
                    again from the text in plain Python
  check MAPS TRUTH  finds each map through MAPS/maps.json alone, by its
                    name and the encoding png16-linear, decodes it by the
                    manifest's own lo and hi (docs/maps.md), and compares
                    it with TRUTH; prints the worst errors and exits 1
                    where one exceeds the case's bounds

Each case is one material per column (two rows alike): axes and normals
in all four quadrants, so a sign or frame convention read differently by
the engine would show.  Plain Python (zlib, struct, math, json)."""
import json
import math
import os
import struct
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pngread import read  # noqa: E402

# kd, ks (relative: the whole capture is scaled below), alpha_x, alpha_y,
# phi_a (deg), theta_n (deg), phi_n (deg)
MATERIALS = [
    ((0.30, 0.20, 0.10), (0.50, 0.50, 0.60), 0.30, 0.10, 30, 10, 120),
    ((0.10, 0.25, 0.40), (0.80, 0.70, 0.60), 0.20, 0.08, 160, 12, -60),
    ((0.40, 0.40, 0.40), (0.30, 0.30, 0.30), 0.45, 0.20, 95, 6, 200),
    ((0.15, 0.10, 0.12), (0.60, 0.55, 0.50), 0.18, 0.07, 3, 8, 10),
    ((0.25, 0.15, 0.30), (0.40, 0.60, 0.50), 0.60, 0.25, 125, 4, -150),
    ((0.20, 0.30, 0.20), (0.60, 0.60, 0.70), 0.25, 0.15, 60, 0, 0),
]

# pixels of a noise-free one-ring Beckmann population (tests/
# test_fit_noise_free.sh's, seed 7) that the defaults left in wrong basins,
# residuals 0.02-0.12, until session 18: a very rough lobe whose normal had
# slid along its long axis, where the grid's three best points all lay
# (docs/fit.md, "Starts"); rendered here, the fit before that session left
# three of these five at residuals of 0.05-0.12, normals up to 13.6 deg off
BASINS = [
    ((0.1739, 0.1997, 0.2274), (0.7370, 0.7179, 0.7930), 0.3401, 0.1763, 64.70, 8.73, 144.10),
    ((0.2722, 0.2283, 0.1368), (0.6695, 0.6897, 0.6640), 0.3352, 0.0984, 69.73, 9.77, -15.22),
    ((0.1450, 0.2877, 0.2341), (0.8344, 0.7830, 0.8484), 0.4668, 0.1968, 154.02, 10.13, 45.34),
    ((0.3979, 0.3357, 0.4511), (1.3014, 1.4795, 1.2631), 0.3307, 0.2228, 131.65, 7.18, -145.07),
    ((0.4165, 0.2025, 0.3470), (1.2667, 1.3660, 1.2076), 0.6209, 0.2295, 85.25, 12.47, -24.94),
]

# rings (theta_i, n, phi0, sense), distribution, p, the materials (default
# MATERIALS), and the bounds checked:
# docs/fit.md's noise-free figures for one ring (phi_a 0.05 deg, normal
# 0.1 deg), and two rings' parameters within 1%
CASES = {
    'ggx_one_ring': {'rings': [(45, 20, 10, -1)], 'distribution': 'ggx',
                     'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1}},
    'beckmann_two_rings': {'rings': [(30, 10, 0, 1), (60, 10, 18, -1)], 'distribution': 'beckmann',
                           'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1, 'alpha_rel': 0.01,
                                      'ks_rel': 0.01, 'kd_rel': 0.01}},
    'exppow_two_rings': {'rings': [(30, 12, 5, 1), (55, 9, 0, 1)], 'distribution': 'exppow', 'p': 0.8,
                         'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1, 'alpha_rel': 0.01,
                                    'ks_rel': 0.01, 'kd_rel': 0.01, 'p_rel': 0.01}},
    # RGBA PNGs, as many renderers write them, with some samples transparent
    # (alpha 0, colour 0): those are masked, not read as black (docs/inputs.md)
    'ggx_two_rings_rgba': {'rings': [(30, 10, 0, 1), (60, 10, 18, -1)], 'distribution': 'ggx', 'alpha': True,
                           'transparent': [(2, 0), (7, 0), (13, 2), (14, 2), (5, 4), (19, 5)],
                           'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1, 'alpha_rel': 0.01,
                                      'ks_rel': 0.01, 'kd_rel': 0.01}},
    'beckmann_basins': {'rings': [(45, 20, 0, 1)], 'distribution': 'beckmann', 'materials': BASINS,
                        'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1}},
    # an 8-bit camera's PNGs: sRGB codes, a black level, and the
    # brightest highlights clipped at 255 (masked, docs/inputs.md), so the
    # bounds are those of 8-bit quantisation, not of noise-free arithmetic
    # a lamp 2 image widths (12 pixels) from the rig's axis, which stands
    # off the images' centre (light_centre, pixels, y down): each pixel
    # sees each light from its own direction, up to some 20 degrees from
    # the ring's, and by the inverse square of its distance (docs/model.md,
    # "A near light"); both rows differ, so the image is rendered per pixel
    'ggx_two_rings_near': {'rings': [(30, 10, 0, 1), (60, 10, 18, -1)], 'distribution': 'ggx',
                           'near': (2.0, 1.25, 1.6),
                           'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1, 'alpha_rel': 0.01,
                                      'ks_rel': 0.01, 'kd_rel': 0.01}},
    # a camera 1.5 image widths (9 pixels) over the images' centre
    # (camera_distance; docs/model.md, "A near camera"): each pixel seen
    # from its own view, up to 16 degrees from +z
    'ggx_two_rings_camera': {'rings': [(30, 10, 0, 1), (60, 10, 18, -1)], 'distribution': 'ggx',
                             'camera': 1.5,
                             'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1, 'alpha_rel': 0.01,
                                        'ks_rel': 0.01, 'kd_rel': 0.01}},
    # the paper's rig: one arm (one ring), its lamp 3 widths from the
    # axis off the centre, the camera 2 widths over the centre
    'ggx_one_ring_near_camera': {'rings': [(45, 20, 0, 1)], 'distribution': 'ggx',
                                 'near': (3.0, 2.5, 0.7), 'camera': 2.0,
                                 'bounds': {'phi_a_deg': 0.05, 'normal_deg': 0.1}},
    'ggx_two_rings_srgb8': {'rings': [(30, 10, 0, 1), (60, 10, 18, -1)], 'distribution': 'ggx',
                            'bit_depth': 8, 'transfer': 'srgb', 'black_level': 3, 'peak': 1.15,
                            'bounds': {'phi_a_deg': 0.2, 'normal_deg': 0.2, 'alpha_rel': 0.025,
                                       'ks_rel': 0.04, 'kd_rel': 0.035}},
}


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def unit(a):
    s = math.sqrt(dot(a, a))
    return [x / s for x in a]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def frame(m):
    """n, t, b of MODEL.md: t0 = (cos phi_a, sin phi_a, 0) made orthogonal to n."""
    pa, tn, pn = math.radians(m[4]), math.radians(m[5]), math.radians(m[6])
    n = [math.sin(tn) * math.cos(pn), math.sin(tn) * math.sin(pn), math.cos(tn)]
    t0 = [math.cos(pa), math.sin(pa), 0.0]
    t = unit([t0[i] - dot(t0, n) * n[i] for i in range(3)])
    return n, t, cross(n, t)


def lam(dist, v, n, t, b, ax, ay):
    a2 = ((dot(v, t) * ax) ** 2 + (dot(v, b) * ay) ** 2) / dot(v, n) ** 2
    if dist == 'ggx':
        return (-1 + math.sqrt(1 + a2)) / 2
    m = 1 / math.sqrt(a2) if a2 > 0 else float('inf')
    return (1 - 1.259 * m + 0.396 * m * m) / (3.535 * m + 2.181 * m * m) if m < 1.6 else 0.0


def reflected(case, m, light, o=(0.0, 0.0, 1.0)):
    """E max(0, n.i) f(i, o) per channel, with E = 1 and o = +z unless given."""
    dist, p = case['distribution'], case.get('p', 1.0)
    kd, ks, ax, ay = m[0], m[1], m[2], m[3]
    n, t, b = frame(m)
    ni = dot(n, light)
    if ni <= 0:
        return [0.0] * 3
    h = unit([light[i] + o[i] for i in range(3)])
    hn = dot(h, n)
    x = (dot(h, t) ** 2 / ax ** 2 + dot(h, b) ** 2 / ay ** 2) / hn ** 2
    norm = math.pi * ax * ay * hn ** 4
    if dist == 'ggx':
        d = 1 / (norm * (1 + x) ** 2)
    elif dist == 'beckmann':
        d = math.exp(-x) / norm
    else:
        d = math.exp(-x ** p) / (norm * math.gamma(1 + 1 / p))
    g = 1 / (1 + lam(dist, light, n, t, b, ax, ay) + lam(dist, o, n, t, b, ax, ay))
    spec = d * g / (4 * ni * dot(n, o))
    return [ni * (kd[c] / math.pi + ks[c] * spec) for c in range(3)]


def lights(case):
    for th, count, phi0, sense in case['rings']:
        for k in range(count):
            ph = math.radians(phi0) + sense * 2 * math.pi * k / count
            yield [math.sin(math.radians(th)) * math.cos(ph), math.sin(math.radians(th)) * math.sin(ph),
                   math.cos(math.radians(th))]


def srgb_to_linear(x):
    return x / 12.92 if x <= 0.04045 else ((x + 0.055) / 1.055) ** 2.4


def linear_to_srgb(v):
    return v * 12.92 if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055


def encode(case, v):
    """The code whose linearisation (docs/inputs.md) is v, clipped to the
    largest code as a camera clips."""
    depth, black = case.get('bit_depth', 16), case.get('black_level', 0)
    top = (1 << depth) - 1
    if case.get('transfer', 'linear') == 'srgb':
        c = top * linear_to_srgb(min(1.0, v + srgb_to_linear(black / top)))
    else:
        c = v * top + black
    return max(0, min(top, round(c)))


def write_png(path, rows, depth):
    """rows: each a list of one RGB triple (or RGBA quadruple) of codes per
    column."""
    nc = len(rows[0][0])
    fmt = '>' + ('H' if depth == 16 else 'B') * nc
    data = b''.join(b'\x00' + b''.join(struct.pack(fmt, *px) for px in row) for row in rows)

    def chunk(kind, data):
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
    ihdr = struct.pack('>IIBBBBB', len(rows[0]), len(rows), depth, 6 if nc == 4 else 2, 0, 0, 0)
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', ihdr) + chunk(b'IDAT', zlib.compress(data)) +
                chunk(b'IEND', b''))


def near(case, light, col, row):
    """The light as pixel (col, row) sees it, and the fraction of the
    axis's irradiance it receives: the light d pixels from the axis (cx, cy)
    along the ring's direction, the pixel's centre at (col + 0.5 - cx,
    cy - (row + 0.5)) from it, +y up; distant lights: the ring's, 1."""
    if 'near' not in case:
        return light, 1.0
    dist, cx, cy = case['near']
    d = dist * len(case.get('materials', MATERIALS))
    v = [d * light[0] - (col + 0.5 - cx), d * light[1] - (cy - (row + 0.5)), d * light[2]]
    return unit(v), d * d / dot(v, v)


def view(case, col, row):
    """Pixel (col, row) as the camera sees it, from the pixel to the
    camera: D image widths over the images' centre (+y up); distant: +z."""
    if 'camera' not in case:
        return (0.0, 0.0, 1.0)
    w = len(case.get('materials', MATERIALS))
    d = case['camera'] * w
    return tuple(unit([-(col + 0.5 - w / 2), -(1.0 - (row + 0.5)), d]))   # two rows: the centre at 1


def shade(case, m, light, col, row):
    i, fall = near(case, light, col, row)
    return [fall * v for v in reflected(case, m, i, view(case, col, row))]


def render(out, name):
    case = CASES[name]
    os.makedirs(out, exist_ok=True)
    mats = case.get("materials", MATERIALS)
    values = [[[shade(case, m, li, col, row) for col, m in enumerate(mats)] for row in range(2)]
              for li in lights(case)]
    # peak < 1: no sample saturates; above 1 the brightest are clipped
    scale = case.get('peak', 0.9) / max(v for img in values for r in img for px in r for v in px)
    top = (1 << case.get('bit_depth', 16)) - 1
    for k, img in enumerate(values):
        rows = [[[encode(case, v * scale) for v in px] for px in r] for r in img]
        if case.get('alpha'):
            rows = [[[0, 0, 0, 0] if (k, i) in case.get('transparent', []) else c + [top]
                     for i, c in enumerate(r)] for r in rows]
        write_png(f'{out}/capture_{k:02d}.png', rows, case.get('bit_depth', 16))
    rings = [{'theta_i': th, 'n': count, 'phi0': phi0, 'sense': sense} for th, count, phi0, sense in case['rings']]
    cfg = {'inputs': {'pattern': 'capture_%02d.png', 'count': len(values)}, 'rings': rings,
           'transfer': case.get('transfer', 'linear'),
           'black_level': case.get('black_level', 0), 'distribution': case['distribution'],
           'output': {'folder': 'maps', 'formats': ['png']}}
    if 'near' in case:
        cfg['light_distance'], cfg['light_centre'] = case['near'][0], list(case['near'][1:])
    if 'camera' in case:
        cfg['camera_distance'] = case['camera']
    json.dump(cfg, open(f'{out}/fit.json', 'w'), indent=1)
    truth = [{'kd': [c * scale for c in m[0]], 'ks': [c * scale for c in m[1]], 'alpha_x': m[2],
              'alpha_y': m[3], 'phi_a': m[4], 'normal': frame(m)[0], 'p': case.get('p', 1.0)}
             for m in case.get("materials", MATERIALS)]
    json.dump({'case': name, 'bounds': case['bounds'], 'pixels': truth}, open(f'{out}/truth.json', 'w'), indent=1)


def load_map(folder, manifest, name):
    """The map's values on row 0, found by name and encoding as docs/maps.md
    says, and half its code step (the PNG's own rounding)."""
    for m in manifest['maps']:
        if m['name'] != name:
            continue
        for f in m['files']:
            if f['encoding'] == 'png16-linear':
                _, _, ch, _, rows = read(os.path.join(folder, f['file']))
                lo, hi = f['lo'], f['hi']
                r = [lo + (hi - lo) * c / 65535 for c in rows[0]]
                return [r[i * ch:(i + 1) * ch] for i in range(len(r) // ch)], 0.5 * (hi - lo) / 65535
        raise SystemExit(f'maps.json lists no png16-linear file for {name}')
    raise SystemExit(f'maps.json has no map named {name}')


def check(folder, truth_path):
    manifest = json.load(open(os.path.join(folder, 'maps.json')))
    truth = json.load(open(truth_path))
    bounds, pixels = truth['bounds'], truth['pixels']
    names = ['phi_a', 'normal', 'alpha_x', 'alpha_y', 'ks', 'kd'] + (['p'] if 'p_rel' in bounds else [])
    loaded = {name: load_map(folder, manifest, name) for name in names}
    maps = {name: v[0] for name, v in loaded.items()}
    step = {name: v[1] for name, v in loaded.items()}
    worst = {key: 0.0 for key in bounds}
    for i, t in enumerate(pixels):
        d = abs(math.degrees(maps['phi_a'][i][0]) - t['phi_a']) % 180
        worst['phi_a_deg'] = max(worst['phi_a_deg'], min(d, 180 - d))
        c = max(-1.0, min(1.0, dot(unit(maps['normal'][i]), t['normal'])))
        worst['normal_deg'] = max(worst['normal_deg'], math.degrees(math.acos(c)))
        # relative errors beyond the map's own rounding (half a code)
        rel = {'alpha_rel': [('alpha_x', maps['alpha_x'][i][0], t['alpha_x']),
                             ('alpha_y', maps['alpha_y'][i][0], t['alpha_y'])],
               'ks_rel': [('ks', a, b) for a, b in zip(maps['ks'][i], t['ks'])],
               'kd_rel': [('kd', a, b) for a, b in zip(maps['kd'][i], t['kd'])],
               'p_rel': [('p', maps['p'][i][0], t['p'])] if 'p' in maps else []}
        for key, triples in rel.items():
            if key in worst:
                worst[key] = max([worst[key]] + [max(0.0, abs(a - b) - step[m]) / b for m, a, b in triples])
    bad = [key for key in bounds if not worst[key] <= bounds[key]]
    print(f"{truth['case']}: " + ', '.join(f'{key} worst {worst[key]:.3g} (bound {bounds[key]})' for key in bounds))
    return 1 if bad else 0


if __name__ == '__main__':
    if len(sys.argv) == 4 and sys.argv[1] == 'render':
        render(sys.argv[2], sys.argv[3])
    elif len(sys.argv) == 4 and sys.argv[1] == 'check':
        sys.exit(check(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(__doc__)
