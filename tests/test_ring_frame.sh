#!/bin/sh
# What docs/capture.md says a fit cannot tell: the model is the same under a
# turn or a mirror image of the sample's plane, so a capture described with
# the light turning the wrong way (sense -1 for +1) is fitted as the
# mirror image of the material (phi_a -> -phi_a, the normal's y -> -y, the
# residual and the roughnesses unchanged), and one described from a phi0
# 30 deg off as the material turned by 30 deg. Measured on a two-ring
# capture (1% noise, tilt up to 15 deg): the engine's fits agree with those
# transforms of the right fit to float rounding on nearly every pixel
# (phi_a within 0.01 deg, the normal within 0.05 deg, roughnesses and
# residual within 1e-3 relative, on 98%). A
# fit whose starts or bounds favoured some absolute azimuth, or a frame
# convention applied in one place and not another, would not.
. "$SRCDIR/tests/lib.sh"

cat >cap.json <<'JSON'
{"scene": "population", "width": 48, "height": 32, "seed": 5, "noise": {"relative": 0.01},
 "population": {"tilt_max": 15}, "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}],
 "output": {"folder": "cap", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet cap.json
run_ok "fit, as rendered" "$SVBRDF" fit --quiet cap/fit.json
python3 - <<'PY' || fail "write the wrong descriptions"
import json
cfg = json.load(open("cap/fit.json"))
for name, change in (("mirror", lambda r: r.update(sense=-r.get("sense", 1))),
                     ("turn", lambda r: r.update(phi0=r.get("phi0", 0) + 30))):
    c = json.loads(json.dumps(cfg))
    for r in c["rings"]:
        change(r)
    c["output"]["folder"] = "maps_" + name
    json.dump(c, open("cap/fit_%s.json" % name, "w"), indent=1)
PY
run_ok "fit, sense -1 for +1" "$SVBRDF" fit --quiet cap/fit_mirror.json
run_ok "fit, phi0 30 deg off" "$SVBRDF" fit --quiet cap/fit_turn.json

# same_fit NAME LABEL ARGS: NAME's maps are the right fit's, transformed by ARGS
same_fit() {
    m=cap/maps_$1 r=cap/maps
    "$TOOLS/mapstat" angle-pi $m/phi_a.exr $r/phi_a.exr $3 --frac-within 0.01 0.98 &&
        pass "$2: phi_a transformed" || fail "$2: phi_a transformed"
    # 0.05 deg: the angle between float unit vectors resolves about 0.02 deg
    "$TOOLS/mapstat" normal $m/normal.exr $r/normal.exr $3 --frac-within 0.05 0.98 &&
        pass "$2: normal transformed" || fail "$2: normal transformed"
    for q in alpha_x alpha_y residual; do
        "$TOOLS/mapstat" relative $m/$q.exr $r/$q.exr --frac-within 1e-3 0.98 &&
            pass "$2: $q unchanged" || fail "$2: $q unchanged"
    done
}
same_fit mirror "sense -1 for +1: the mirror image" --mirror
same_fit turn "phi0 30 deg off: turned by 30 deg" "--turn -30"
# and not the untransformed maps: the wrong description does change phi_a
"$TOOLS/mapstat" angle-pi cap/maps_turn/phi_a.exr cap/maps/phi_a.exr --frac-within 1 0.5 >/dev/null &&
    fail "phi0 30 deg off left phi_a where it was" || pass "phi0 30 deg off moves phi_a (the fit cannot tell, the maps show it)"
finish
