#!/bin/sh
# svbrdf render (issue 6): the ground-truth maps rendered under one of a
# noise-free capture's lights give that photograph back (within 4 codes of
# 65535, 6e-5 of full scale: the maps hold the canonical form, an equivalent
# parameter set that float evaluates a little differently; measured 3);
# the maps fitted to the capture re-render every photo at >= 60 dB PSNR;
# fitted to the same capture with 1% noise, >= 40 dB against the noise-free
# photos.
. "$SRCDIR/tests/lib.sh"

for noise in 0 0.01; do
    cat >s$noise.json <<JSON
{"scene": "population", "width": 40, "height": 32, "seed": 21, "rings": [{"theta_i": 45, "n": 12}],
 "noise": {"relative": $noise}, "population": {"tilt_max": 10},
 "output": {"folder": "c$noise", "formats": ["exr"]}}
JSON
    run_ok "synth noise $noise" "$SVBRDF" synth --quiet s$noise.json
    run_ok "fit noise $noise" "$SVBRDF" fit --quiet c$noise/fit.json
done
run_ok "render the truth under light 0" "$SVBRDF" render c0/truth --light 45 0 --out truth0.png
python3 "$SRCDIR/tests/png_compare.py" truth0.png c0/capture_00.png 4 &&
    pass "the truth under the capture's light is its photograph" || fail "render --light"
run_ok "re-render the noise-free capture" "$SVBRDF" render c0/maps --capture c0/fit.json --out r0
grep "PSNR .* overall" out.txt
worst=$(sed -n 's/.*worst \([0-9.]*\) dB.*/\1/p' out.txt)
awk -v w="$worst" 'BEGIN { exit !(w >= 60) }' && pass "noise-free: every image >= 60 dB (worst $worst)" ||
    fail "noise-free: worst $worst dB < 60"
[ -f r0/render_error.exr ] && [ -f r0/render_report.json ] && pass "report and error map" || fail "report"
run_ok "re-render the 1% capture against the noise-free photos" "$SVBRDF" render c0.01/maps --capture c0/fit.json --out r1
grep "PSNR .* overall" out.txt
worst=$(sed -n 's/.*worst \([0-9.]*\) dB.*/\1/p' out.txt)
awk -v w="$worst" 'BEGIN { exit !(w >= 40) }' && pass "1% noise: every image >= 40 dB (worst $worst)" ||
    fail "1% noise: worst $worst dB < 40"
expect_error "render without a light" none "give MAPS_DIR, --out and one of --light or --capture" \
    "$SVBRDF" render c0/maps --out x.png
expect_error "maps that are not there" none "maps: cannot open" "$SVBRDF" render nowhere --light 30 0 --out x.png
finish
