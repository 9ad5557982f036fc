"""make_pin.py OUT_DIR: the photographs of a capture that show an upright
pin's shadow, for `svbrdf rig` (tests/test_rig.sh), written from the
geometry of docs/capture.md alone: 16-bit gray PNGs of 128 x 128 pixels, a
textured, noisy surface, the pin standing at (64.5, 60.5) (pixel
coordinates, pixel centres at +0.5), 24 pixels high; in each photograph
its shadow runs from the base away from the light, h tan(theta_i) long, 3
pixels wide and ending square, at 30% of the surface's brightness, and the pin's top is a
bright dot of radius 2. Two rings: 8 images at 30 degrees, phi0 20, sense
1; 8 at 60 degrees, phi0 200, sense -1 (azimuths counter-clockwise from
+x, +y up on screen). Writes OUT_DIR/pin_NN.png and OUT_DIR/fit.json.
With --jitter DEG: each light stands up to DEG degrees off its step and up
to DEG / 2 above or below its ring's elevation (drawn from a seed of their
own), as a light moved by hand; fit.json still gives the rings' steps and
elevations, and OUT_DIR/lights.json each light's true azimuth and
elevation, ring by ring ({"azimuths": [[...], ...], "elevations": ...}).
With --near D U V [CX CY]: the lights stand D image widths from the
image's centre, or from the rig's axis at (CX, CY) (pixel coordinates, as
U, V) (docs/model.md, "A near light"), the pin at (U, V) and 16 pixels high
(its shadows kept within the image): its shadow is the pin's projection
from the light, and fit.json gives "light_distance": D (and
"light_centre": [CX, CY])."""
import json
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_png_layouts import png  # noqa: E402

W = H = 128
U0, V0, HEIGHT = 64.5, 60.5, 24.0
RINGS = [{"theta_i": 30, "n": 8, "phi0": 20, "sense": 1}, {"theta_i": 60, "n": 8, "phi0": 200, "sense": -1}]


def in_shadow(px, py, ax, ay, bx, by, half_width):
    """whether (px, py) lies in the strip from (ax, ay) to (bx, by), HALF_WIDTH
    to either side: a pin's shadow, ending square where the pin's top does"""
    dx, dy = bx - ax, by - ay
    t = ((px - ax) * dx + (py - ay) * dy) / (dx * dx + dy * dy)
    return 0 <= t <= 1 and abs((px - ax) * dy - (py - ay) * dx) / math.hypot(dx, dy) < half_width


def tip(phi, theta, near, u0, v0, height, centre):
    """the shadow's tip in pixel coordinates, the light at azimuth PHI,
    elevation THETA (degrees) from the rig's axis at CENTRE (pixel
    coordinates): distant, or NEAR image widths away (the pin's top
    projected from the light)"""
    t, p = math.radians(theta), math.radians(phi)
    if not near:
        length = height * math.tan(t)
        # +y up on screen, so rows run the other way
        return u0 - length * math.cos(p), v0 + length * math.sin(p)
    d = near * W
    lx, ly, lz = d * math.sin(t) * math.cos(p), d * math.sin(t) * math.sin(p), d * math.cos(t)
    cx, cy = centre
    bx, by = u0 - cx, cy - v0         # the base, from the axis, +y up
    k = height / (lz - height)        # the top's ray from the light, on to the ground
    sx, sy = bx + (bx - lx) * k, by + (by - ly) * k
    return sx + cx, cy - sy


def photograph(phi, theta, rnd, near=0.0, u0=U0, v0=V0, height=HEIGHT, centre=(W / 2, H / 2)):
    """the rows of one photograph, the light at azimuth PHI, elevation THETA (degrees)"""
    tx, ty = tip(phi, theta, near, u0, v0, height, centre)
    U, V = u0, v0
    rows = []
    for v in range(H):
        row = []
        for u in range(W):
            x, y = u + 0.5, v + 0.5
            g = 30000 + 4000 * math.sin(x / 5.0) * math.cos(y / 7.0) + rnd.gauss(0, 400)
            if in_shadow(x, y, U, V, tx, ty, 1.5):
                g *= 0.3
            if math.hypot(x - U, y - V) < 2:
                g = 50000
            row.append((max(0, min(65535, int(round(g)))),))
        rows.append(row)
    return rows


def main():
    near, u0, v0, centre = 0.0, U0, V0, None
    if len(sys.argv) in (6, 8) and sys.argv[2] == "--near":
        near, u0, v0 = (float(a) for a in sys.argv[3:6])
        if len(sys.argv) == 8:
            centre = [float(a) for a in sys.argv[6:8]]
    elif len(sys.argv) not in (2, 4) or (len(sys.argv) == 4 and sys.argv[2] != "--jitter"):
        sys.exit(__doc__)
    out = sys.argv[1]
    jitter = float(sys.argv[3]) if len(sys.argv) == 4 else 0.0
    os.makedirs(out, exist_ok=True)
    rnd, moved = random.Random(3), random.Random(11)
    k, true, up = 0, [], []
    for ring in RINGS:
        true.append([])
        up.append([])
        for j in range(ring["n"]):
            phi = ring["phi0"] + ring["sense"] * 360.0 * j / ring["n"]
            theta = ring["theta_i"]
            if jitter:
                phi = (phi + moved.uniform(-jitter, jitter)) % 360.0
                theta += moved.uniform(-jitter / 2, jitter / 2)
            true[-1].append(round(phi, 3))
            up[-1].append(round(theta, 3))
            with open(os.path.join(out, "pin_%02d.png" % k), "wb") as f:
                f.write(png(W, H, 16, 0, photograph(phi, theta, rnd, near, u0, v0, 16.0 if near else HEIGHT,
                                                      centre or (W / 2, H / 2))))
            k += 1
    with open(os.path.join(out, "fit.json"), "w") as f:
        cfg = {"inputs": {"pattern": "pin_%02d.png", "count": k}, "rings": RINGS}
        if near:
            cfg["light_distance"] = near
        if centre:
            cfg["light_centre"] = centre
        json.dump(cfg, f, indent=1)
    if jitter:
        with open(os.path.join(out, "lights.json"), "w") as f:
            json.dump({"azimuths": true, "elevations": up}, f)


if __name__ == "__main__":
    main()
