#!/bin/sh
# Numerical robustness (issue 7): the `extremes` scene's eight columns (no
# light, pure diffuse, pure specular, isotropic, the sharpest lobe, the
# roughest, a 19.5 deg tilt, barely lit) and every other scene, with every
# distribution, give finite maps only (tests/nanscan reads every value of
# every map), and the pixels that cannot be fitted say so by their flags:
# no light -> no_signal; isotropic and roughest -> isotropic; pure diffuse
# -> ill_determined (ks and the lobe are free). The reverse too: the
# stripes (alpha_x / alpha_y = 3.6 everywhere, seen by one ring of 12) are
# not called isotropic on more than 30% of their pixels, though one ring
# leaves their roughness ratio uncertain (the rule before session 16, a
# ratio within two standard errors of 1, called 85-95% of them isotropic
# with their axis known to 0.02 deg).
. "$SRCDIR/tests/lib.sh"

for d in ggx beckmann exppow; do
    cat >e_$d.json <<JSON
{"scene": "extremes", "width": 64, "height": 16, "seed": 3, "distribution": "$d", "p": 1.5,
 "rings": [{"theta_i": 45, "n": 20}], "noise": {"relative": 0.005},
 "output": {"folder": "e_$d", "formats": ["exr"]}}
JSON
    run_ok "synth extremes $d" "$SVBRDF" synth --quiet e_$d.json
    run_ok "fit extremes $d" "$SVBRDF" fit --quiet e_$d/fit.json
    "$TOOLS/nanscan" e_$d/maps e_$d/truth && pass "extremes $d: every value finite" ||
        fail "extremes $d: a map holds NaN or infinity"
    # flag bits (docs/maps.md): 1 isotropic, 2 no_signal, 5 ill_determined
    "$TOOLS/flagfrac" e_$d/maps/flags.exr 0 8 2 --min 0.99 && pass "$d: no light is no_signal" ||
        fail "$d: no light is no_signal"
    "$TOOLS/flagfrac" e_$d/maps/flags.exr 8 64 2 --max 0 && pass "$d: lit pixels are not no_signal" ||
        fail "$d: lit pixels are not no_signal"
    "$TOOLS/flagfrac" e_$d/maps/flags.exr 8 16 5 --min 0.99 && pass "$d: pure diffuse is ill_determined" ||
        fail "$d: pure diffuse is ill_determined"
    "$TOOLS/flagfrac" e_$d/maps/flags.exr 24 32 1 --min 0.9 && pass "$d: isotropic is isotropic" ||
        fail "$d: isotropic is isotropic"
    "$TOOLS/flagfrac" e_$d/maps/flags.exr 40 48 1 --min 0.9 && pass "$d: roughest is isotropic" ||
        fail "$d: roughest is isotropic"
done

# every other scene, small, with every distribution, 1% noise, two loops
for scene in uniform stripes disc tilted population texture; do
    for d in ggx beckmann exppow; do
        cat >s.json <<JSON
{"scene": "$scene", "width": 16, "height": 16, "seed": 5, "distribution": "$d", "p": 0.7,
 "rings": [{"theta_i": 40, "n": 12}], "noise": {"relative": 0.01},
 "output": {"folder": "s_${scene}_$d", "formats": ["exr"]}}
JSON
        run_ok "synth $scene $d" "$SVBRDF" synth --quiet s.json
        run_ok "fit $scene $d" "$SVBRDF" fit --quiet s_${scene}_$d/fit.json
        "$TOOLS/nanscan" s_${scene}_$d/maps >nan.txt && pass "$scene $d: every value finite" ||
            { cat nan.txt; fail "$scene $d: a map holds NaN or infinity"; }
        if [ $scene = stripes ]; then
            "$TOOLS/flagfrac" s_stripes_$d/maps/flags.exr 0 16 1 --max 0.3 &&
                pass "stripes $d: anisotropic, their axis known, not isotropic" ||
                fail "stripes $d: anisotropic, their axis known, not isotropic"
        fi
    done
done
finish
