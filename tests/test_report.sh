#!/bin/sh
# svbrdf report (issue 6): report.html and viewer.html are written beside
# the maps; the samples they embed for the chosen pixels are the capture's
# own values (read back from its PNGs by tests/pngread.py), the fitted curve
# passes through them (noise-free capture), the embedded planes decode to
# the maps; the default choice spreads over the residual, from the best
# pixel to the worst; bad arguments fail with a message and no file.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<JSON
{"scene": "population", "width": 40, "height": 32, "seed": 5, "rings": [{"theta_i": 45, "n": 12}],
 "population": {"tilt_max": 10}, "output": {"folder": "c", "formats": ["png", "exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit" "$SVBRDF" fit --quiet c/fit.json
run_ok "report with chosen pixels" "$SVBRDF" report c/maps --capture c/fit.json --pixel 3,5 --pixel 39,31 --pixel 0,0 --out r1
[ -s r1/report.html ] && [ -s r1/viewer.html ] && pass "both files written" || fail "report.html or viewer.html missing"
if python3 "$SRCDIR/tests/report_data.py" r1/report.html c/capture_%02d.png 12 >chk.txt; then
    pass "$(cat chk.txt)"
else
    fail "embedded data"
    cat chk.txt
fi
grep -q '/\*@SVBRDF_DATA@\*/' r1/report.html && fail "the data marker is still in report.html" ||
    pass "the data replaced the template's marker"

# a ring whose lights alternate 40 and 50 deg (rings[].elevations): each
# sample carries the fit at its own light, which passes through it, and the
# curve at the ring's theta_i (45) does not
sed 's/"rings": \[{"theta_i": 45, "n": 12}\]/"rings": [{"n": 12, "elevations": [40, 50, 40, 50, 40, 50, 40, 50, 40, 50, 40, 50]}]/; s/"folder": "c"/"folder": "zz"/' s.json >zz.json
run_ok "synth, lights at two elevations" "$SVBRDF" synth --quiet zz.json
run_ok "fit, lights at two elevations" "$SVBRDF" fit --quiet zz/fit.json
run_ok "report, lights at two elevations" "$SVBRDF" report zz/maps --capture zz/fit.json --pixel 3,5 --pixel 20,16 --out r3
if python3 "$SRCDIR/tests/report_data.py" r3/report.html zz/capture_%02d.png 12 >chk.txt &&
    grep -q "the curve at the ring's theta_i up to" chk.txt; then
    pass "$(cat chk.txt)"
else
    fail "embedded data, lights at two elevations"
    cat chk.txt
fi

run_ok "report by default (a spread over the residual)" "$SVBRDF" report c/maps --capture c/fit.json
python3 - c/maps/report.html c/maps/residual.png <<'PY' >spread.txt && pass "$(cat spread.txt)" || { fail "default pixels"; cat spread.txt; }
import json, sys
html = open(sys.argv[1]).read()
data, _ = json.JSONDecoder().raw_decode(html[html.index('const DATA = ') + 13:].replace('<\\/', '</'))
res = sorted(p['residual'] for p in data['pixels'])
st = {s['name']: s for s in data['stats']}['residual']
# the choice runs from near the best pixel to the worst one
ok = len(res) >= 5 and res[0] <= st['p5'] and res[-1] == st['max'] and res[len(res) // 2] >= st['p5']
print(f'{len(res)} pixels, residuals {res[0]:.3g} .. {res[-1]:.3g} (p5 {st["p5"]:.3g}, max {st["max"]:.3g})')
sys.exit(0 if ok else 1)
PY

run_ok "report on ground truth, no capture" "$SVBRDF" report c/truth --out r2
grep -q '"has_samples":false' r2/report.html && pass "without a capture, no samples are claimed" ||
    fail "has_samples is not false"

# output.report in a fit configuration: the fit writes both files itself
sed 's/"folder":\t"maps"/"folder": "maps2", "report": true/' c/fit.json >c/fit_report.json
run_ok "fit with output.report" "$SVBRDF" fit --quiet c/fit_report.json
[ -s c/maps2/report.html ] && [ -s c/maps2/viewer.html ] && grep -q '"has_samples":true' c/maps2/report.html &&
    pass "the fit wrote report.html and viewer.html, with samples" || fail "output.report: files missing"
sed 's/"folder":\t"maps"/"folder": "maps3", "report": true, "formats": ["png"]/' c/fit.json >c/fit_bad.json
expect_error "output.report without EXR maps" c/maps3 'put "exr" in output.formats' "$SVBRDF" fit c/fit_bad.json

sed 's/"width": 40, "height": 32/"width": 20, "height": 16/; s/"folder": "c"/"folder": "small"/' s.json >small.json
run_ok "a smaller capture" "$SVBRDF" synth --quiet small.json
mkdir -p bad
expect_error "a pixel outside the maps" bad "--pixel 40,0 is outside the 40x32 maps" \
    "$SVBRDF" report c/maps --pixel 40,0 --out bad
expect_error "a capture of another size" bad "the capture's region is" \
    "$SVBRDF" report c/maps --capture small/fit.json --out bad
expect_error "a malformed pixel" bad "--pixel needs X,Y" "$SVBRDF" report c/maps --pixel 3 --out bad
finish
