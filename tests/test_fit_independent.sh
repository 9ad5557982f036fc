#!/bin/sh
# Independent solver (issue 3): on a 200-pixel sample of a one-ring capture
# (N = 20, rule switched off) and of a two-ring capture (30 + 60 deg,
# N = 10 + 10), both 1% noise, GGX, tilt up to 15 deg, scipy's least_squares
# minimises its own implementation of MODEL.md from the ground truth; the
# engine's final cost, from its own Fourier start, must be <= 1.01 x that
# cost on >= 98% of the pixels.
# And the engine's sigma_relight map against the script relight_sigma.py's
# own propagation of the data's covariance to the relit rendering: within
# 0.2% (median) and 3% (p99) where it is below 1, the flag at 0.1 agreeing
# on 99% of the pixels.
. "$SRCDIR/tests/lib.sh"

if ! /usr/bin/python3 -c "import numpy, scipy" 2>/dev/null; then
    echo "SKIP: /usr/bin/python3 lacks numpy or scipy (Debian: python3-numpy python3-scipy)"
    exit 77
fi
cat >one.json <<'JSON'
{"scene": "population", "width": 40, "height": 25, "seed": 31,
 "rings": [{"theta_i": 45, "n": 20}], "distribution": "ggx", "noise": {"relative": 0.01},
 "population": {"tilt_max": 15}, "output": {"folder": "one", "formats": ["exr"]}}
JSON
cat >two.json <<'JSON'
{"scene": "population", "width": 40, "height": 25, "seed": 32,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 9}], "distribution": "ggx",
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15}, "output": {"folder": "two", "formats": ["exr"]}}
JSON
for c in one two; do
    run_ok "synth $c" "$SVBRDF" synth --quiet $c.json
done
# the one-ring rule off: the cost is then the data's alone, as scipy's
/usr/bin/python3 -c "
import json; c = json.load(open('one/fit.json')); c['fit']['one_ring_rule'] = {'prior': 'none'}
json.dump(c, open('one/fit_norule.json', 'w'))"
run_ok "fit one ring, rule off" "$SVBRDF" fit --quiet one/fit_norule.json
run_ok "fit two rings" "$SVBRDF" fit --quiet two/fit.json
for c in one two; do
    cfg=$c/fit.json
    [ $c = one ] && cfg=one/fit_norule.json
    "$TOOLS/dump_pixels" $cfg $c/maps $c/truth 5 >$c.txt || fail "dump $c"
    if /usr/bin/python3 "$SRCDIR/tests/independent_fit.py" $c.txt 1.01 0.98; then
        pass "$c: the engine reaches scipy's minimum"
    else
        fail "$c: the engine's cost exceeds scipy's"
    fi
    if /usr/bin/python3 "$SRCDIR/tests/relight_sigma.py" $c.txt 0.002 0.03; then
        pass "$c: sigma_relight as an independent propagation gives it"
    else
        fail "$c: sigma_relight differs from an independent propagation"
    fi
done
finish
