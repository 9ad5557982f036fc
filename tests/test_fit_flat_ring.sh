#!/bin/sh
# One ring over untilted normals (issue 3; the demo's kind of capture): the
# ridge of (ks, alpha) that one ring leaves free is flat there, so the
# one-ring rule decides where on it a pixel lies.  The disc scene (true ks
# 1.9-2.3): no pixel may end in the ridge's corner at fit.ks_max with a lobe
# 20 times too sharp.  Before bound unknowns could be let go (docs/fit.md,
# "The Levenberg-Marquardt solver"), 1.6-4.4% of these pixels sat there,
# ks 70 times the truth: the descent direction wanted a larger ks, and with
# ks held the fit could not move along the ridge.
. "$SRCDIR/tests/lib.sh"

for noise in 0.005 0.01; do
    cat >d$noise.json <<JSON
{"scene": "disc", "width": 96, "height": 96, "rings": [{"theta_i": 45, "n": 20}], "distribution": "ggx",
 "noise": {"relative": $noise}, "seed": 7, "output": {"folder": "d$noise", "formats": ["exr"]}}
JSON
    run_ok "synth, noise $noise" "$SVBRDF" synth --quiet d$noise.json
    run_ok "fit, noise $noise" "$SVBRDF" fit d$noise/fit.json
    grep "^fit:" err.txt | tail -2
    grep -q "have ks at fit.ks_max" err.txt && fail "noise $noise: pixels at fit.ks_max" ||
        pass "noise $noise: no pixel at fit.ks_max"
    "$TOOLS/mapstat" relative d$noise/maps/ks.exr d$noise/truth/ks.exr --frac-within 20 1 &&
        pass "noise $noise: ks within a factor 21 of the truth everywhere" ||
        fail "noise $noise: a ks beyond a factor 21 of the truth"
    # reported, not asserted: one ring does not promise relighting
    "$TOOLS/relight_check" d$noise/maps d$noise/truth --relight
done
finish
