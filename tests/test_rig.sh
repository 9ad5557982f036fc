#!/bin/sh
# svbrdf rig (docs/capture.md, "Checking the ring"): a capture whose photos
# show an upright pin's shadow (tests/make_pin.py: written from the
# geometry alone, two rings: 8 at 30 deg, phi0 20, sense 1; 8 at 60 deg,
# phi0 200, sense -1; the pin 24 px high on a textured, noisy surface).
# With the configuration that made it, every ring agrees and the measured
# phi0 and theta_i are within 1 deg of the truth; a configuration with the
# second ring's sense flipped, the first's phi0 30 deg off, or the second's
# theta_i 15 deg off is reported ring by ring and exits 1; a base where no
# shadow is (a shallow texture dip, or the broad dark wedge of a highlight's
# pattern: the demo without a pin) exits 1 naming it; bad arguments exit 2.
# With the lights 2 image widths away (light_distance) and the pin off the
# centre, the shadows' directions are turned into the lights' from the
# centre: the rings agree, and disagree taken for distant.
. "$SRCDIR/tests/lib.sh"

run_ok "make the pin's photographs" python3 "$SRCDIR/tests/make_pin.py" pin
"$SVBRDF" rig pin/fit.json --pin 64.5 60.5 --height 24 >rig.txt 2>rig_err.txt
rc=$?
sed 's/^/   | /' rig.txt
[ $rc -eq 0 ] && [ "$(grep -c ': agrees$' rig.txt)" -eq 2 ] && pass "the right rings: both agree, exit 0" ||
    fail "the right rings: exit $rc, $(cat rig_err.txt)"
# measured against the truth: ring 0 phi0 20, theta_i 30; ring 1 phi0 200, theta_i 60
python3 - rig.txt <<'PY' && pass "phi0 and theta_i within 1 deg of the truth" || fail "measured phi0 / theta_i"
import re, sys
truth = {0: (20, 1, 30), 1: (200, -1, 60)}
found = 0
for line in open(sys.argv[1]):
    m = re.match(r"rig: rings\[(\d)\]: the shadows say phi0 ([\d.]+), sense (-?1), theta_i ([\d.]+)", line)
    if m:
        r, phi0, sense, theta = int(m[1]), float(m[2]), int(m[3]), float(m[4])
        t = truth[r]
        d = abs((phi0 - t[0] + 180) % 360 - 180)
        print(f"   ring {r}: phi0 {phi0} (truth {t[0]}, off {d:.2f}), sense {sense}, theta_i {theta} (truth {t[2]})")
        if d > 1 or sense != t[1] or abs(theta - t[2]) > 1:
            sys.exit(1)
        found += 1
sys.exit(found != 2)
PY
[ "$(grep -c "^rig: inputs\[[0-9]*\]: shadow at" rig_err.txt)" -eq 16 ] && pass "a line a photograph on stderr" ||
    fail "lines a photograph: $(head -2 rig_err.txt)"

# wrong_ring NAME RING KEY VALUE: pin/fit_NAME.json, rings[RING].KEY = VALUE
wrong_ring() {
    python3 - "$@" <<'PY' || fail "write pin/fit_$1.json"
import json, sys
name, ring, key, value = sys.argv[1], int(sys.argv[2]), sys.argv[3], float(sys.argv[4])
cfg = json.load(open("pin/fit.json"))
cfg["rings"][ring][key] = int(value) if key == "sense" else value
json.dump(cfg, open("pin/fit_%s.json" % name, "w"))
PY
}
# disagrees NAME LABEL MESSAGE: rig on pin/fit_NAME.json exits 1 and prints MESSAGE
disagrees() {
    "$SVBRDF" rig pin/fit_$1.json --pin 64.5 60.5 --height 24 --quiet >rig.txt 2>rig_err.txt
    rc=$?
    if [ $rc -eq 1 ] && grep -qF -- "$3" rig.txt && grep -q "the rings disagree with the pin's shadows" rig_err.txt; then
        pass "$2: exit 1, '$(grep -F -- "$3" rig.txt | cut -c1-110)'"
    else
        fail "$2: exit $rc: $(cat rig.txt rig_err.txt)"
    fi
}
wrong_ring sense 1 sense 1
disagrees sense "ring 1's sense flipped" "rig: rings[1]: sense: the light turns clockwise as the images go, the configuration says 1"
wrong_ring phi0 0 phi0 50
disagrees phi0 "ring 0's phi0 30 deg off" "rig: rings[0]: phi0 is 30."
wrong_ring theta 1 theta_i 45
disagrees theta "ring 1's theta_i 15 deg off" "rig: rings[1]: theta_i is 15."
"$SVBRDF" rig pin/fit_theta.json --pin 64.5 60.5 --quiet >rig.txt 2>rig_err.txt &&
    pass "without --height, theta_i is not checked: exit 0" || fail "without --height: $(cat rig.txt rig_err.txt)"
# the same flip given on the command line (--set, docs/config.md)
"$SVBRDF" rig pin/fit.json --pin 64.5 60.5 --height 24 --quiet --set 'rings[1].sense=1' >rig.txt 2>rig_err.txt
[ $? -eq 1 ] && grep -qF "rig: rings[1]: sense: the light turns clockwise as the images go, the configuration says 1" rig.txt &&
    pass "ring 1's sense flipped by --set: reported" || fail "rig --set: $(cat rig.txt rig_err.txt)"

# lights moved by hand, each up to 8 deg off its step and 4 deg off its
# ring's elevation: the steps and the elevations disagree, and rig prints
# the azimuths and elevations the shadows say, ready for "azimuths" and
# "elevations"; given those, each light agrees (the printed ones within 1
# deg of the truth); one azimuth 10 deg off, or one elevation 5 deg off,
# is named
run_ok "make the pin's photographs, lights off their steps" python3 "$SRCDIR/tests/make_pin.py" hand --jitter 8
"$SVBRDF" rig hand/fit.json --pin 64.5 60.5 --height 24 --quiet >rig.txt 2>rig_err.txt
rc=$?
sed 's/^/   | /' rig.txt
python3 - rig.txt hand/lights.json hand/fit.json hand/fit_measured.json <<'PY' && [ $rc -eq 1 ] &&
import json, re, sys
true = json.load(open(sys.argv[2]))
cfg = json.load(open(sys.argv[3]))
said = {"azimuths": {}, "elevations": {}}
for line in open(sys.argv[1]):
    m = re.match(r'rig: rings\[(\d)\]: "(azimuths|elevations)": \[(.*)\]$', line.strip())
    if m:
        said[m[2]][int(m[1])] = [float(a) for a in m[3].split(",")]
for key in said:
    assert sorted(said[key]) == [0, 1], "%s printed for rings %s" % (key, sorted(said[key]))
worst = max(abs((a - t + 180) % 360 - 180) for r in (0, 1) for a, t in zip(said["azimuths"][r], true["azimuths"][r]))
up = max(abs(a - t) for r in (0, 1) for a, t in zip(said["elevations"][r], true["elevations"][r]))
print("   printed: azimuths worst %.2f deg, elevations worst %.2f deg from the lights' true ones" % (worst, up))
assert worst <= 1 and up <= 1
for r in (0, 1):
    ring = cfg["rings"][r]
    cfg["rings"][r] = {"n": ring["n"], "azimuths": said["azimuths"][r], "elevations": said["elevations"][r]}
json.dump(cfg, open(sys.argv[4], "w"))
PY
    pass "lights off their steps and elevations: exit 1, both printed within 1 deg" || fail "lights off their steps: exit $rc"
"$SVBRDF" rig hand/fit_measured.json --pin 64.5 60.5 --height 24 --quiet >rig.txt 2>rig_err.txt &&
    [ "$(grep -c ': agrees$' rig.txt)" -eq 2 ] && pass "the printed azimuths and elevations given: both rings agree, exit 0" ||
    fail "the printed azimuths given: $(cat rig.txt rig_err.txt)"
grep "configured azimuth" rig.txt | head -1
python3 -c "
import json; c = json.load(open('hand/fit_measured.json')); c['rings'][1]['azimuths'][5] += 10
json.dump(c, open('hand/fit_off.json', 'w'))
c['rings'][1]['azimuths'][5] -= 10; c['rings'][0]['elevations'][2] += 5
json.dump(c, open('hand/fit_up.json', 'w'))" || fail "write hand/fit_off.json, hand/fit_up.json"
"$SVBRDF" rig hand/fit_off.json --pin 64.5 60.5 --height 24 --quiet >rig.txt 2>rig_err.txt
[ $? -eq 1 ] && grep -q "rig: rings\[1\]: every light within 1[01]\.[0-9] deg of its configured azimuth (the farthest, image 5 of the ring" rig.txt &&
    pass "one azimuth 10 deg off: named, exit 1" || fail "one azimuth 10 deg off: $(cat rig.txt rig_err.txt)"
"$SVBRDF" rig hand/fit_up.json --pin 64.5 60.5 --height 24 --quiet >rig.txt 2>rig_err.txt
[ $? -eq 1 ] && grep -q "rig: rings\[0\]: image 2 of the ring is lit from [0-9.]* deg of elevation, [45]\.[0-9] deg from its configured" rig.txt &&
    pass "one elevation 5 deg off: named, exit 1" || fail "one elevation 5 deg off: $(cat rig.txt rig_err.txt)"

# near lights (light_distance 2, docs/model.md "A near light"): a pin off
# the images' centre sees each light from another direction than the
# centre does, and rig turns the shadow's direction into the light's from
# the centre, with the pin's height or (the azimuth) at the ring's elevation
run_ok "make the pin's photographs, the lights 2 widths away" \
    python3 "$SRCDIR/tests/make_pin.py" near --near 2 84.5 48.5
"$SVBRDF" rig near/fit.json --pin 84.5 48.5 --height 16 --radius 3 8 >rig.txt 2>rig_err.txt
rc=$?
sed 's/^/   | /' rig.txt
python3 - rig.txt <<'PY' && [ $rc -eq 0 ] && grep -q "2 image widths from the images' centre (light_distance): azimuth" rig_err.txt &&
import re, sys
truth = {0: (20, 1, 30), 1: (200, -1, 60)}
found = 0
for line in open(sys.argv[1]):
    m = re.match(r"rig: rings\[(\d)\]: the shadows say phi0 ([\d.]+), sense (-?1), theta_i ([\d.]+).*: agrees$", line)
    if m:
        t = truth[int(m[1])]
        found += abs((float(m[2]) - t[0] + 180) % 360 - 180) <= 1 and int(m[3]) == t[1] and abs(float(m[4]) - t[2]) <= 1
sys.exit(found != 2)
PY
    pass "near lights: both rings agree, phi0 and theta_i within 1 deg of the truth" ||
    fail "near lights: exit $rc, $(cat rig.txt rig_err.txt)"
"$SVBRDF" rig near/fit.json --pin 84.5 48.5 --radius 3 8 --quiet >rig.txt 2>rig_err.txt &&
    [ "$(grep -c ': agrees$' rig.txt)" -eq 2 ] && pass "near lights without the height: both rings agree" ||
    fail "near lights without the height: $(cat rig.txt rig_err.txt)"
"$SVBRDF" rig near/fit.json --pin 84.5 48.5 --height 16 --radius 3 8 --set light_distance=0 --quiet >rig.txt 2>rig_err.txt
[ $? -eq 1 ] && grep -q "rig: rings\[1\]: .*DISAGREES" rig.txt &&
    pass "near lights taken for distant: the lights off their steps, exit 1" ||
    fail "near lights taken for distant should disagree: $(cat rig.txt rig_err.txt)"
# the rig's axis off the images' centre (light_centre [40, 90], pixels, y
# down; make_pin.py draws the shadows from lights around it)
run_ok "make the pin's photographs, the rig's axis at (40, 90)" \
    python3 "$SRCDIR/tests/make_pin.py" axis --near 2 84.5 48.5 40 90
"$SVBRDF" rig axis/fit.json --pin 84.5 48.5 --height 16 --radius 3 8 >rig.txt 2>rig_err.txt &&
    [ "$(grep -c ': agrees$' rig.txt)" -eq 2 ] &&
    grep -q "2 image widths from the rig's axis at (40, 90) (light_distance, light_centre): azimuth" rig_err.txt &&
    pass "the rig's axis at light_centre: both rings agree" || fail "light_centre: $(cat rig.txt rig_err.txt)"
# where the axis is, from the shadows (the pin's height and
# light_distance): each ring's lights on a circle about it
axis_from_shadows() { # X Y WANT_HINT: the measured axis within 1.5 px of (X, Y), and
    # a light_centre hint where WANT_HINT is 1
    python3 - rig.txt "$@" <<'PY'
import re, sys
text = open(sys.argv[1]).read()
x, y, want = float(sys.argv[2]), float(sys.argv[3]), sys.argv[4] == "1"
m = re.search(r"rig: the rig's axis, from the shadows: \(([\d.]+), ([\d.]+)\) of the images, [\d.]+ px from the one taken", text)
hint = re.search(r'give "light_centre": \[([\d.]+), ([\d.]+)\]', text)
print("the axis from the shadows: %s, light_centre hint: %s" % (m and m.groups(), hint and hint.groups()))
ok = m and abs(float(m[1]) - x) <= 1.5 and abs(float(m[2]) - y) <= 1.5 and (hint is not None) == want
ok = ok and (not want or (hint[1], hint[2]) == (m[1], m[2]))
sys.exit(not ok)
PY
}
axis_from_shadows 40 90 0 && pass "the axis measured from the shadows within 1.5 px of light_centre (40, 90), no hint" ||
    fail "the axis from the shadows: $(cat rig.txt)"
"$SVBRDF" rig axis/fit.json --pin 84.5 48.5 --height 16 --radius 3 8 --set light_centre=null --quiet >rig.txt 2>rig_err.txt
[ $? -eq 1 ] && [ "$(grep -c ': DISAGREES$' rig.txt)" -eq 2 ] &&
    pass "the same lights taken around the images' centre: both rings off their steps, exit 1" ||
    fail "the axis taken at the images' centre should disagree: $(cat rig.txt rig_err.txt)"
axis_from_shadows 40 90 1 && grep -q "set light_centre first, then run rig again" rig.txt &&
    pass "taken around the images' centre: the axis measured at (40, 90) all the same, and light_centre suggested" ||
    fail "the light_centre hint: $(cat rig.txt)"
"$SVBRDF" rig near/fit.json --pin 84.5 48.5 --height 16 --radius 3 8 --quiet >rig.txt 2>rig_err.txt
axis_from_shadows 64 64 0 && pass "the axis at the images' centre measured there, no hint" ||
    fail "the axis at the images' centre: $(cat rig.txt)"
"$SVBRDF" rig near/fit.json --pin 84.5 48.5 --height 16 --radius 3 8 --quiet \
    --set 'rings[0].elevations=[25, 35, 25, 35, 25, 35, 25, 35]' >rig.txt 2>rig_err.txt
grep -q "rig: rings\[0\]: its lights stand at several elevations, not on one circle: the rig's axis is not measured from it" rig.txt &&
    [ "$(grep -c 'its lights circle the point' rig.txt)" -eq 1 ] && axis_from_shadows 64 64 0 &&
    pass "a ring at several elevations left out of the axis, the other ring's measured" ||
    fail "the axis with a ring at several elevations: $(cat rig.txt)"

# the demo's brushed disc, no pin: its highlight darkens a broad wedge of
# azimuths (77 deg), no pin's narrow shadow
expect_error "no pin on the demo's disc" none "no shadow around the pin at (64, 64): the dark azimuths span 77 deg" \
    "$SVBRDF" rig "$SRCDIR/configs/demo.json" --pin 64 64 --quiet
expect_error "a base where no shadow is" none "inputs[0]: 'pin/pin_00.png': no shadow around the pin at (20, 20)" \
    "$SVBRDF" rig pin/fit.json --pin 20 20 --quiet
"$SVBRDF" rig pin/fit.json --height 24 >/dev/null 2>rig_err.txt
[ $? -eq 2 ] && grep -q "give CONFIG and --pin U V" rig_err.txt && pass "no --pin: exit 2" || fail "no --pin: $(cat rig_err.txt)"
"$SVBRDF" rig pin/fit.json --pin 64.5 x >/dev/null 2>rig_err.txt
[ $? -eq 2 ] && grep -q "needs two numbers U V" rig_err.txt && pass "a bad --pin: exit 2" || fail "a bad --pin: $(cat rig_err.txt)"
finish
