#!/bin/sh
# Highlights clipped below saturation_level (src/clipcheck.c): a capture
# rewritten as a sensor clipping at code 45000 would store it (and again
# as a 12-bit raw scaled into 16 bits, clipping at 45008) is fitted with a
# warning per channel naming the code and the saturation_level that masks
# it; with that level set, no warning, the clipped samples are masked and
# the roughness comes back near the unclipped capture's (taken as data,
# it is far off). No warning where nothing is clipped: the same capture
# unclipped and scaled to 12 bits, and noise-free scenes whose uniform
# regions put many samples at one code (stripes, disc) in 8 and 16 bits.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 48, "height": 32, "seed": 3,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
mkdir -p c/k c/t c/u
python3 "$SRCDIR/tests/clip_pngs.py" c/capture_%02d.png 20 45000 c/k/capture_%02d.png || fail "clip at 45000"
python3 "$SRCDIR/tests/clip_pngs.py" c/capture_%02d.png 20 65520 c/t/capture_%02d.png 16 || fail "12 bits"
python3 "$SRCDIR/tests/clip_pngs.py" c/capture_%02d.png 20 45008 c/u/capture_%02d.png 16 || fail "12 bits, clip"
for d in k t u; do fit_json_for c $d png; done

run_ok "fit the unclipped capture" "$SVBRDF" fit --quiet c/fit.json
grep -q "sit at code" err.txt && fail "a clip found where there is none: $(cat err.txt)" ||
    pass "unclipped: no warning"
run_ok "fit the capture clipped at 45000" "$SVBRDF" fit --quiet c/fit_k.json
n=$(grep -c "channel [RGB]: [0-9]* samples ([0-9.]*%) sit at code 45000, the largest read" err.txt)
[ "$n" -eq 3 ] && grep -qF '"saturation_level": 45000 masks them' err.txt &&
    pass "clipped: each channel's clip named, and the level that masks it" ||
    fail "clipped at 45000: $n channels named: $(cat err.txt)"
run_ok "fit it with saturation_level 45000" "$SVBRDF" fit --quiet c/fit_k.json \
    --set saturation_level=45000 --set output.folder=maps_km
grep -q "sit at code" err.txt && fail "warned with the level set: $(cat err.txt)" ||
    pass "clipped, level set: no warning"
"$TOOLS/flagfrac" c/maps_km/flags.exr 0 48 0 --min 0.05 >mf.txt 2>&1 &&
    "$TOOLS/flagfrac" c/maps_k/flags.exr 0 48 0 --max 0 >/dev/null 2>&1 &&
    pass "the pixels with clipped samples flagged masked with the level set ($(cat mf.txt)), none without" ||
    fail "masked flag: $(cat mf.txt)"
p95() { "$TOOLS/mapstat" relative "$1"/alpha_y.exr c/truth/alpha_y.exr | sed -n 's/.* p95 \([^ ]*\) .*/\1/p'; }
a=$(p95 c/maps) b=$(p95 c/maps_k) m=$(p95 c/maps_km)
echo "alpha_y relative error p95: unclipped $a, clipped taken as data $b, clipped masked $m"
python3 -c "import sys; a, b, m = map(float, sys.argv[1:]); sys.exit(not (m <= 2 * a and b >= 3 * a))" "$a" "$b" "$m" &&
    pass "masked, alpha_y p95 within twice the unclipped capture's; taken as data, beyond three times" ||
    fail "alpha_y p95: unclipped $a, as data $b, masked $m"

run_ok "fit the 12-bit capture" "$SVBRDF" fit --quiet c/fit_t.json
grep -q "sit at code" err.txt && fail "12 bits: a clip found where there is none: $(cat err.txt)" ||
    pass "12 bits, unclipped: no warning"
run_ok "fit the 12-bit capture clipped at 45008" "$SVBRDF" fit --quiet c/fit_u.json
[ "$(grep -c "sit at code 45008" err.txt)" -eq 3 ] && pass "12 bits, clipped: each channel's clip named" ||
    fail "12 bits, clipped at 45008: $(cat err.txt)"

for sc in stripes disc; do
    for bits in 8 16; do
        cat >$sc$bits.json <<JSON
{"scene": "$sc", "width": 64, "height": 48, "bit_depth": $bits, "rings": [{"theta_i": 45, "n": 12}],
 "output": {"folder": "$sc$bits"}}
JSON
        "$SVBRDF" synth --quiet $sc$bits.json >/dev/null 2>&1 || fail "synth $sc $bits"
        run_ok "fit noise-free $sc, $bits bits" "$SVBRDF" fit --quiet $sc$bits/fit.json
        grep -q "sit at code" err.txt && fail "$sc, $bits bits: a clip found in uniform regions: $(cat err.txt)" ||
            pass "$sc, $bits bits, noise-free: no warning"
    done
done
finish
