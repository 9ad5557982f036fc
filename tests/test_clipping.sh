#!/bin/sh
# Highlights clipped below saturation_level (src/clipcheck.c): a capture
# rewritten as a sensor clipping at code 45000 would store it (and again
# as a 12-bit raw scaled into 16 bits, clipping at 45008) is fitted with a
# warning per channel naming the code and the saturation_level that masks
# it; with that level set, no warning, the clipped samples are masked and
# the roughness comes back near the unclipped capture's (taken as data,
# it is far off). The warning comes once, as soon as the bands read show
# the clip. The same for float images (OpenEXR) clipped at 0.68 and
# saturation_value; saturation_value on codes, or saturation_level on
# floats, is refused. No warning where nothing is clipped: the same
# captures unclipped and scaled to 12 bits, and noise-free scenes whose
# uniform regions put many samples at one code or value (stripes, disc) in
# 8 and 16 bits and float.
. "$SRCDIR/tests/lib.sh"

# no_clip LABEL: the last command warned of no clip
no_clip() {
    grep -q "sit at" err.txt && fail "$1: a clip found: $(cat err.txt)" || pass "$1: no warning"
}
p95() { "$TOOLS/mapstat" relative "$1"/alpha_y.exr "$2"/truth/alpha_y.exr | sed -n 's/.* p95 \([^ ]*\) .*/\1/p'; }

# clip_case LABEL DIR AT KEY VALUE: DIR/fit.json (a capture) is fitted
# without a warning; DIR/fit_k.json (its images clipped, maps into
# DIR/maps_k) with one per channel naming AT ("code 45000", "the value
# 0.68") and "KEY": VALUE as the cure; with --set KEY=VALUE, no warning,
# the pixels with clipped samples flagged masked (none without), and
# alpha_y's p95 error within twice the unclipped capture's (taken as data:
# beyond three times).
clip_case() {
    cl=$1 cd=$2 cat_=$3 ck=$4 cv=$5
    run_ok "$cl: fit the unclipped capture" "$SVBRDF" fit --quiet $cd/fit.json
    no_clip "$cl, unclipped"
    run_ok "$cl: fit the clipped capture" "$SVBRDF" fit --quiet $cd/fit_k.json
    n=$(grep -c "channel [RGB]: [0-9]* samples ([0-9.]*%) sit at $cat_, the largest read" err.txt)
    [ "$n" -eq 3 ] && grep -qF "\"$ck\": $cv masks them" err.txt &&
        pass "$cl, clipped: each channel's clip named, and the setting that masks it" ||
        fail "$cl, clipped: $n channels named: $(cat err.txt)"
    run_ok "$cl: fit it with $ck $cv" "$SVBRDF" fit --quiet $cd/fit_k.json --set $ck=$cv --set output.folder=maps_km
    no_clip "$cl, clipped, $ck set"
    "$TOOLS/flagfrac" $cd/maps_km/flags.exr 0 48 0 --min 0.05 >mf.txt 2>&1 &&
        "$TOOLS/flagfrac" $cd/maps_k/flags.exr 0 48 0 --max 0 >/dev/null 2>&1 &&
        pass "$cl: the pixels with clipped samples flagged masked with $ck set ($(cat mf.txt)), none without" ||
        fail "$cl: masked flag: $(cat mf.txt)"
    a=$(p95 $cd/maps $cd) b=$(p95 $cd/maps_k $cd) m=$(p95 $cd/maps_km $cd)
    echo "$cl: alpha_y relative error p95: unclipped $a, clipped taken as data $b, clipped masked $m"
    python3 -c "import sys; a, b, m = map(float, sys.argv[1:]); sys.exit(not (m <= 2 * a and b >= 3 * a))" \
        "$a" "$b" "$m" &&
        pass "$cl, masked: alpha_y p95 within twice the unclipped capture's; taken as data, beyond three times" ||
        fail "$cl: alpha_y p95: unclipped $a, as data $b, masked $m"
}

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
clip_case "16-bit" c "code 45000" saturation_level 45000

# in bands of 4 rows: said once, from the first bands, before the last is read
run_ok "fit the clipped capture in bands of 4 rows" "$SVBRDF" fit --quiet --tile 4 c/fit_k.json --out early
[ "$(grep -c "samples ([0-9.]*% of those read so far) sit at code 45000" err.txt)" -eq 3 ] &&
    [ "$(grep -c 'masks them' err.txt)" -eq 1 ] &&
    pass "in bands: warned once, before the last band was read" || fail "in bands: $(cat err.txt)"

run_ok "fit the 12-bit capture" "$SVBRDF" fit --quiet c/fit_t.json
no_clip "12 bits, unclipped"
run_ok "fit the 12-bit capture clipped at 45008" "$SVBRDF" fit --quiet c/fit_u.json
[ "$(grep -c "sit at code 45008" err.txt)" -eq 3 ] && pass "12 bits, clipped: each channel's clip named" ||
    fail "12 bits, clipped at 45008: $(cat err.txt)"

# float images: a converter clipping at 0.68, masked by saturation_value
sed 's/"seed": 3,/"seed": 3, "bit_depth": 32,/; s/"folder": "c"/"folder": "f"/' s.json >f.json
run_ok "synth in float" "$SVBRDF" synth --quiet f.json
mkdir -p f/k
for k in 00 01 02 03 04 05 06 07 08 09 10 11 12 13 14 15 16 17 18 19; do
    "$TOOLS/clip_exr" f/capture_$k.exr f/k/capture_$k.exr 0.68 >/dev/null || fail "clip_exr $k"
done
sed 's|capture_%02d.exr|k/capture_%02d.exr|; s|"folder":[[:space:]]*"maps"|"folder": "maps_k"|' f/fit.json >f/fit_k.json
clip_case "float" f "the value 0.68" saturation_value 0.68
expect_error "saturation_value on 16-bit codes" c/maps_bad "saturation_value: 0.5 is for float images" \
    "$SVBRDF" fit c/fit.json --set saturation_value=0.5 --set output.folder=maps_bad
expect_error "saturation_level on float values" f/maps_bad "a clip's value is masked by saturation_value" \
    "$SVBRDF" fit f/fit.json --set saturation_level=60000 --set output.folder=maps_bad

for sc in stripes disc; do
    for bits in 8 16 32; do
        cat >$sc$bits.json <<JSON
{"scene": "$sc", "width": 64, "height": 48, "bit_depth": $bits, "rings": [{"theta_i": 45, "n": 12}],
 "output": {"folder": "$sc$bits", "formats": ["exr"]}}
JSON
        "$SVBRDF" synth --quiet $sc$bits.json >/dev/null 2>&1 || fail "synth $sc $bits"
        run_ok "fit noise-free $sc, $bits bits" "$SVBRDF" fit --quiet $sc$bits/fit.json
        no_clip "$sc, $bits bits, noise-free"
    done
done
finish
