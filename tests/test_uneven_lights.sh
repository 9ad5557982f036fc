#!/bin/sh
# Lights that do not stand at even steps or at their ring's elevation
# (moved by hand, a rig whose stops are off): rings[].azimuths gives each image's light azimuth as measured
# (svbrdf rig prints them from a pin's shadow, tests/test_rig.sh), in place
# of phi0 and sense. A two-ring population (10 + 10 images, 0.5% noise,
# normals tilted up to 10 deg, 80 x 40), each light drawn up to 6 deg off
# its step: fitted with the azimuths, the maps are as accurate as the issue
# asks of two rings and the residual is the noise's; fitted as even steps
# (the rings' phi0 and sense), phi_a and the normal are off by degrees and
# the residual is several times the noise. Lights over 270 deg only (a
# quarter of the ring without one) fit as well. The frame is phi0's: a ring
# given as its even steps' azimuths fits the maps of phi0 and sense (sense
# -1 too), to float rounding (the normals to the 0.02 deg floor of mapstat's
# acos: found byte-identical here). Lights above or below their ring's
# elevation (each drawn up to 4 deg off): rings[].elevations gives each
# one's; fitted with them, the two-ring bounds again; fitted at the rings'
# theta_i, the roughnesses and ks far off. Refused: azimuths beside phi0 or
# sense, of another length, out of range, two lights at one azimuth;
# elevations of another length or out of range.
. "$SRCDIR/tests/lib.sh"

python3 - <<'PY' || fail "write the scenes"
import json, random
rnd = random.Random(5)
base = {"scene": "population", "width": 80, "height": 40, "seed": 31,
        "noise": {"relative": 0.005}, "population": {"tilt_max": 10}}
def scene(name, rings):
    d = dict(base, rings=rings, output={"folder": name, "formats": ["exr"]})
    json.dump(d, open(name + ".json", "w"), indent=1)
scene("hand", [{"theta_i": 30, "n": 10, "azimuths": [round(36 * j + rnd.uniform(-6, 6), 2) for j in range(10)]},
               {"theta_i": 60, "n": 10, "azimuths": [round(9 + 36 * j + rnd.uniform(-6, 6), 2) for j in range(10)]}])
scene("gap", [{"theta_i": 30, "n": 10, "azimuths": [27 * j for j in range(10)]},
              {"theta_i": 60, "n": 10, "azimuths": [9 + 27 * j for j in range(10)]}])
scene("even", [{"theta_i": 30, "n": 10, "phi0": 20}, {"theta_i": 60, "n": 10, "phi0": 200, "sense": -1}])
up = random.Random(7)
scene("tilted", [{"n": 10, "elevations": [round(30 + up.uniform(-4, 4), 2) for j in range(10)]},
                 {"theta_i": 60, "n": 10, "phi0": 9, "elevations": [round(60 + up.uniform(-4, 4), 2) for j in range(10)]}])
PY
for s in hand gap even tilted; do
    run_ok "synth $s" "$SVBRDF" synth --quiet $s.json
done
grep -q '"azimuths"' hand/fit.json && pass "synth's fit.json gives the azimuths" || fail "synth's fit.json"

# two_rings NAME DIR: the issue's two-ring bounds on the lobes of NAME/DIR
two_rings() {
    "$TOOLS/mapstat" relative $1/$2/alpha_x.exr $1/truth/alpha_x.exr --where $1/truth/ks.exr 1e-6 1e9 --median-max 0.01 --p95-max 0.05 &&
        "$TOOLS/mapstat" relative $1/$2/alpha_y.exr $1/truth/alpha_y.exr --where $1/truth/ks.exr 1e-6 1e9 --median-max 0.01 --p95-max 0.05 &&
        "$TOOLS/mapstat" relative $1/$2/ks.exr $1/truth/ks.exr --where $1/truth/ks.exr 1e-6 1e9 --median-max 0.02 &&
        "$TOOLS/mapstat" relative $1/$2/kd.exr $1/truth/kd.exr --where $1/truth/ks.exr 1e-6 1e9 --median-max 0.03 &&
        "$TOOLS/mapstat" angle-pi $1/$2/phi_a.exr $1/truth/phi_a.exr --median-max 0.15 &&
        "$TOOLS/mapstat" normal $1/$2/normal.exr $1/truth/normal.exr --median-max 0.5
}
# accurate NAME LABEL: NAME/fit.json fitted, at the two-ring bounds with
# the residual at the noise (0.5%)
accurate() {
    run_ok "fit, $2" "$SVBRDF" fit $1/fit.json
    res=$(median_residual)
    two_rings $1 maps && awk -v r="${res:-1}" 'BEGIN { printf "median relative residual %s\n", r; exit !(r <= 0.0075) }' &&
        pass "$2: the two-ring bounds, residual at the noise" || fail "$2"
}
# rings_as NAME DIR PYTHON: NAME/DIR.json, NAME/fit.json with its rings
# replaced by the value of PYTHON (over "rings", the file's) and its maps in NAME/DIR
rings_as() {
    python3 - "$@" <<'PY' || fail "write $1/$2.json"
import json, sys
name, folder, expr = sys.argv[1:4]
d = json.load(open(name + "/fit.json"))
d["rings"] = eval(expr, {"rings": d["rings"]})
d["output"]["folder"] = folder
json.dump(d, open("%s/%s.json" % (name, folder), "w"), indent=1)
PY
}
accurate hand "lights off their steps, with their azimuths"
rings_as hand steps '[{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}]'
run_ok "fit the same as even steps" "$SVBRDF" fit hand/steps.json
res=$(median_residual)
"$TOOLS/mapstat" angle-pi hand/steps/phi_a.exr hand/truth/phi_a.exr --median-max 0.5 && fail "as steps, phi_a should be off" ||
    pass "as even steps: phi_a off by more than 0.5 deg (median)"
"$TOOLS/mapstat" normal hand/steps/normal.exr hand/truth/normal.exr
awk -v r="${res:-0}" 'BEGIN { printf "median relative residual %s\n", r; exit !(r >= 0.015) }' &&
    pass "as even steps: residual 3 times the noise" || fail "as even steps: residual"

accurate gap "lights over 270 deg (a quarter of each ring without one)"

# the frame: the even rings given as their azimuths fit the maps of phi0 and sense
run_ok "fit the even rings" "$SVBRDF" fit even/fit.json
rings_as even listed '[{"theta_i": r["theta_i"], "n": r["n"],
    "azimuths": [r["phi0"] + r["sense"] * 360.0 * j / r["n"] for j in range(r["n"])]} for r in rings]'
run_ok "fit the even rings as azimuths" "$SVBRDF" fit even/listed.json
"$TOOLS/mapstat" angle-pi even/listed/phi_a.exr even/maps/phi_a.exr --frac-within 0.001 0.99 &&
    "$TOOLS/mapstat" relative even/listed/alpha_x.exr even/maps/alpha_x.exr --frac-within 1e-4 0.99 &&
    "$TOOLS/mapstat" normal even/listed/normal.exr even/maps/normal.exr --frac-within 0.05 0.99 &&
    pass "azimuths in phi0's frame (a sense -1 ring among them): the same maps" || fail "azimuths' frame"
run_ok "inspect the listed rings" "$SVBRDF" inspect even/listed.json --json
python3 -c "
import json, sys
d = json.load(open('$work/out.txt'))
phi = [e['phi'] for e in d['inputs']]
want = [(20 + 36 * j) % 360 for j in range(10)] + [(200 - 36 * j) % 360 for j in range(10)]
worst = max(abs((a - b + 180) % 360 - 180) for a, b in zip(phi, want))
print('inspect: azimuths within %.2g deg of the rings' % worst); sys.exit(worst > 1e-6)" &&
    pass "inspect lists each light's azimuth" || fail "inspect's azimuths"

# elevations: each light's own; without them, the rings' theta_i (ring 0's
# left out: the mean of its elevations)
accurate tilted "lights off their rings' elevations, with theirs"
rings_as tilted level '[{k: v for k, v in r.items() if k != "elevations"} for r in rings]'
python3 -c "import json; print('ring 0 at theta_i %.3f (the mean of its elevations)' % json.load(open('tilted/level.json'))['rings'][0]['theta_i'])"
run_ok "fit the same at the rings' elevations" "$SVBRDF" fit tilted/level.json
res=$(median_residual)
"$TOOLS/mapstat" relative tilted/level/alpha_x.exr tilted/truth/alpha_x.exr --where tilted/truth/ks.exr 1e-6 1e9 --median-max 0.03 &&
    fail "at the rings' elevations, alpha_x should be off" || pass "at the rings' elevations: alpha_x off by more than 3% (median)"
awk -v r="${res:-0}" 'BEGIN { printf "median relative residual %s\n", r; exit !(r >= 0.015) }' &&
    pass "at the rings' elevations: residual 3 times the noise" || fail "at the rings' elevations: residual"
run_ok "inspect the tilted lights" "$SVBRDF" inspect tilted/fit.json --json
python3 -c "
import json, sys
d = json.load(open('$work/out.txt'))
got = [e['theta_i'] for e in d['inputs']]
cfg = json.load(open('tilted/fit.json'))
want = [t for r in cfg['rings'] for t in r['elevations']]
worst = max(abs(a - b) for a, b in zip(got, want))
print('inspect: elevations within %.2g deg of the configuration' % worst); sys.exit(worst > 1e-9)" &&
    pass "inspect lists each light's elevation" || fail "inspect's elevations"

expect_error "azimuths beside phi0" bad1 "rings[0]: \"azimuths\" gives every light's azimuth, so \"phi0\" and \"sense\" would not be used" \
    "$SVBRDF" fit even/listed.json --set 'rings[0].phi0=5' --set output.folder=bad1
expect_error "azimuths of another length" bad2 "rings[1].azimuths: expected an array of 10 numbers" \
    "$SVBRDF" fit even/listed.json --set 'rings[1].azimuths=[1, 2, 3]' --set output.folder=bad2
expect_error "an azimuth out of range" bad3 "rings[0].azimuths[2]: expected a number of degrees in [-360, 360]" \
    "$SVBRDF" fit even/listed.json --set 'rings[0].azimuths=[0, 36, 400, 108, 144, 180, 216, 252, 288, 324]' --set output.folder=bad3
expect_error "two lights at one azimuth" bad4 "rings[0].azimuths: images 0 and 9 are lit from the same azimuth (0.00 and 360.00 degrees)" \
    "$SVBRDF" fit even/listed.json --set 'rings[0].azimuths=[0, 36, 72, 108, 144, 180, 216, 252, 288, 360]' --set output.folder=bad4
expect_error "elevations of another length" bad5 "rings[0].elevations: expected an array of 10 numbers" \
    "$SVBRDF" fit tilted/fit.json --set 'rings[0].elevations=[30, 31]' --set output.folder=bad5
expect_error "an elevation out of range" bad6 "rings[1].elevations[0]: expected a number of degrees in [1, 85]" \
    "$SVBRDF" fit tilted/fit.json --set 'rings[1].elevations=[90, 60, 60, 60, 60, 60, 60, 60, 60, 60]' --set output.folder=bad6
finish
