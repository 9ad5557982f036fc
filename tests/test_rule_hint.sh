#!/bin/sh
# A centre from the capture (docs/fit.md, "The one-ring rule"): on a
# one-ring capture the pixels whose roughness the capture determines
# (tilted normals) show where the material's lies; where that is a factor
# 1.5 or more from the rule's centre (0.35), the fit moves the rule there
# (fit.one_ring_rule.recentre: "rougher" by default, "both", "never") or
# says so.
#   rough (alpha_y 0.3-0.7): by default every pixel is fitted again,
#     centred within a factor 1.25 of the truth's geometric mean; the relit
#     error's p95 and alpha_x's relative error p95 fall by a quarter at
#     least against the rule left at 0.35 ("never", which names the same
#     centre in its hint; measured 0.77 -> 0.29 and 0.58 -> 0.40 at
#     100 x 100); the maps are those of that centre given as
#     fit.one_ring_rule.alpha, byte for byte, and maps.json says which
#     centre was applied and how; with "align" the images are registered
#     once, by the first pass;
#   sharp (alpha_y 0.02-0.1): by default no second pass (a lobe fitted too
#     sharp relights worse), a hint below the rule's by a factor 1.5 and
#     within a factor 1.6 of the truth's; "both" refits there, and
#     alpha_x's p95 falls by a fifth at least (2.5 -> 1.7);
#   issue 3's population: the centre kept, one pass, the maps of "never";
#   two rings: no rule, no hint.
. "$SRCDIR/tests/lib.sh"

HINT="centres the rule on it"
REFIT="every pixel is fitted again with the rule centred on"

# capture NAME ALPHA_Y_LO ALPHA_Y_HI RINGS: 80 x 80 pixels of the issue's
# population but for alpha_y, 1% noise, synthesised and fitted as it comes
capture() {
    cat >"$1.json" <<JSON
{"scene": "population", "width": 80, "height": 80, "seed": 140, "rings": $4, "distribution": "ggx",
 "noise": {"relative": 0.01},
 "population": {"alpha_y": [$2, $3], "anisotropy": [1.25, 4], "peak_ratio": [1, 10], "tilt_max": 15},
 "output": {"folder": "$1", "formats": ["exr"]}}
JSON
    run_ok "synth $1" "$SVBRDF" synth --quiet "$1.json"
    run_ok "fit $1" "$SVBRDF" fit "$1/fit.json"
}

# the truth's geometric mean of sqrt(alpha_x alpha_y), from the truth maps
# as dump_pixels reads them (an independent reader of the EXR files)
truth_centre() {
    "$TOOLS/dump_pixels" "$1/fit.json" "$1/maps" "$1/truth" 1 |
        awk '$1 == "truth" { s += 0.5 * log($8 * $9); n++ } END { printf "%.4f\n", exp(s / n) }'
}

# p95: the p95 in what a tool printed, read from stdin
p95() { sed -n 's/.* p95 \([0-9.e+-]*\).*/\1/p' | head -1; }

# hinted: the centre the hint in err.txt names, or nothing
hinted() { sed -n 's/.*fit\.one_ring_rule\.alpha=\([0-9.e+-]*\) .*/\1/p' err.txt | head -1; }
# refitted: the centre of the second pass err.txt announces, or nothing
refitted() { sed -n "s/.*$REFIT \([0-9.e+-]*\) .*/\1/p" err.txt | head -1; }
# passes: how many passes over the capture err.txt shows
passes() { grep -c '^fit: .* pixels in ' err.txt; }

# p95s NAME A B: the relit error's and alpha_x's p95 in NAME/A ($r0, $x0)
# and NAME/B ($r1, $x1)
p95s() {
    r0=$("$TOOLS/relight_check" $1/$2 $1/truth --relight 2>&1 | p95)
    r1=$("$TOOLS/relight_check" $1/$3 $1/truth --relight 2>&1 | p95)
    x0=$("$TOOLS/mapstat" relative $1/$2/alpha_x.exr $1/truth/alpha_x.exr 2>&1 | p95)
    x1=$("$TOOLS/mapstat" relative $1/$3/alpha_x.exr $1/truth/alpha_x.exr 2>&1 | p95)
    echo "   $1: relit p95 $r0 -> $r1, alpha_x p95 $x0 -> $x1"
}

# same_maps A B: every map file of folder A identical to B's, byte for byte
# (maps.json tells them apart: overrides, one_ring_rule)
same_maps() {
    bad=
    for f in "$1"/*.exr; do cmp -s "$f" "$2/$(basename "$f")" || bad="$bad $(basename "$f")"; done
    [ -z "$bad" ]
}

# rule NAME DIR: maps.json's one_ring_rule of NAME/DIR, as Python prints it
rule() {
    /usr/bin/python3 -c "import json; print(json.load(open('$1/$2/maps.json')).get('one_ring_rule'))"
}

ONE='[{"theta_i": 45, "n": 20, "phi0": 5}]'

capture rough 0.3 0.7 "$ONE"
a=$(refitted)
t=$(truth_centre rough)
echo "   rough: refitted at $a, the truth's centre $t"
[ -n "$a" ] && [ "$(passes)" -eq 2 ] && pass "rough: a second pass, centred on $a" || fail "rough: no second pass"
grep -q "$HINT" err.txt && fail "rough: a hint besides the refit" || pass "rough: no hint after the refit"
awk -v a="$a" -v t="$t" 'BEGIN { exit !(a < 1.25 * t && a > t / 1.25) }' &&
    pass "rough: the centre within a factor 1.25 of the truth's" || fail "rough: centre $a, the truth's $t"
[ "$(rule rough maps)" = "{'alpha': $a, 'weight': 1, 'recentre': 'rougher', 'recentred_from': 0.35}" ] &&
    pass "rough: maps.json's one_ring_rule names the centre applied and the first pass's" ||
    fail "rough: maps.json's one_ring_rule $(rule rough maps)"
# "never": the rule left at 0.35, and the hint names the same centre, which
# maps.json's summary gives to scripts (docs/maps.md, "summary")
run_ok "rough: recentre never" "$SVBRDF" fit rough/fit.json --set output.folder=maps0 \
    --set fit.one_ring_rule.recentre=never
[ "$(hinted)" = "$a" ] && [ "$(passes)" -eq 1 ] && pass "rough, never: one pass, a hint naming $a" ||
    fail "rough, never: hint '$(hinted)', $(passes) passes"
/usr/bin/python3 -c "import json,sys; d=json.load(open('rough/maps0/maps.json'))['summary']['determined']; \
sys.exit(0 if d['mean_roughness'] == float('$a') and 0.05 * 6400 < d['pixels'] < 6400 else 1)" &&
    pass "rough, never: maps.json's summary holds that centre" || fail "rough, never: maps.json's determined"
[ "$(rule rough maps0)" = "{'alpha': 0.35, 'weight': 1, 'recentre': 'never', 'recentred_from': None}" ] &&
    pass "rough, never: maps.json's one_ring_rule" || fail "rough, never: one_ring_rule $(rule rough maps0)"
p95s rough maps0 maps
awk -v a="$r0" -v b="$r1" 'BEGIN { exit !(b <= 0.75 * a) }' &&
    pass "rough: relit p95 down by a quarter, refitted" || fail "rough: relit p95 $r0 -> $r1"
awk -v a="$x0" -v b="$x1" 'BEGIN { exit !(b <= 0.75 * a) }' &&
    pass "rough: alpha_x p95 down by a quarter" || fail "rough: alpha_x p95 $x0 -> $x1"
# the refit is the fit at that centre given
run_ok "rough: at the refit's centre" "$SVBRDF" fit rough/fit.json --set output.folder=maps2 \
    --set fit.one_ring_rule.alpha="$a"
grep -q "$HINT" err.txt && fail "rough: a hint at its own centre"
[ "$(passes)" -eq 1 ] && same_maps rough/maps2 rough/maps &&
    pass "rough: the refit's maps identical to a fit at its centre (one pass)" || fail "rough: maps differ:$bad"
# with "align", the refit reads the images through the first pass's
# warps: registered once (ECC's line per image, 19), and the maps are those
# of the fit at the refit's centre with the same registration (ECC cannot
# match these random pixels well: its failures are let through, leaving
# the warps as they come)
ALIGN="--set align.model=translation --set align.min_correlation=0.01 --set align.on_failure=skip --tile 20"
run_ok "rough, aligned" "$SVBRDF" fit rough/fit.json --set output.folder=maps_al2 $ALIGN --progress 0.0001
v=$(refitted)
# the refit's progress lines say which pass they count (bands of 20 rows:
# a line after each but the last)
[ "$(grep -c '^fit: second pass, band [1-3]/4, ' err.txt)" -eq 3 ] && [ "$(grep -c '^fit: band [1-3]/4, ' err.txt)" -eq 3 ] &&
    pass "rough, aligned: the second pass's progress lines say so" || fail "rough, aligned: progress lines"

n=$(grep -c '^align: inputs\[' err.txt)
[ -n "$v" ] && [ "$n" -eq 19 ] && grep -q "^fit: the images registered as the first pass registered them" err.txt &&
    pass "rough, aligned: registered once ($n images), refitted at $v" ||
    fail "rough, aligned: centre '$v', $n ECC lines"
run_ok "rough, aligned, at the refit's centre" "$SVBRDF" fit rough/fit.json --set output.folder=maps_al \
    --set fit.one_ring_rule.alpha="$v" $ALIGN
same_maps rough/maps_al rough/maps_al2 && cmp -s rough/maps_al/warps.json rough/maps_al2/warps.json &&
    pass "rough, aligned: the refit's maps and warps identical to the fit's at its centre" ||
    fail "rough, aligned: differ:$bad"

capture sharp 0.02 0.1 "$ONE"
a=$(hinted)
t=$(truth_centre sharp)
echo "   sharp: hinted centre $a, the truth's $t"
[ -n "$a" ] && [ "$(passes)" -eq 1 ] && [ -z "$(refitted)" ] &&
    grep -q "$HINT: maps nearer the truth, but a lobe fitted too sharp relights worse" err.txt &&
    pass "sharp: one pass, and a hint that says why not two" || fail "sharp: $(passes) passes, hint '$a'"
awk -v a="$a" -v t="$t" 'BEGIN { exit !(a < 0.35 / 1.5 && a < 1.6 * t && a > t / 1.6) }' &&
    pass "sharp: the hinted centre below the rule's, within a factor 1.6 of the truth's" ||
    fail "sharp: hinted centre $a, the truth's $t"
run_ok "sharp: recentre both" "$SVBRDF" fit sharp/fit.json --set output.folder=maps_both \
    --set fit.one_ring_rule.recentre=both
[ "$(refitted)" = "$a" ] && [ "$(passes)" -eq 2 ] && pass "sharp, both: refitted at the hinted centre" ||
    fail "sharp, both: refitted at '$(refitted)'"
p95s sharp maps maps_both   # the relit p95 is reported only: it grows (docs/fit.md)
awk -v a="$x0" -v b="$x1" 'BEGIN { exit !(b <= 0.8 * a) }' &&
    pass "sharp, both: alpha_x p95 down by a fifth" || fail "sharp, both: alpha_x p95 $x0 -> $x1"

# issue 3's population: its determined pixels lie near 0.35, and the rule
# stays there: one pass, the maps of "never"
capture issue 0.05 0.5 "$ONE"
grep 'within a factor 1.5' err.txt
grep -q "within a factor 1.5 of the one-ring rule's 0.35: the rule stays centred there" err.txt &&
    [ "$(passes)" -eq 1 ] && ! grep -q "$HINT" err.txt &&
    pass "issue's population: the centre kept, one pass, no hint" || fail "issue's population: $(passes) passes"
run_ok "issue's population: recentre never" "$SVBRDF" fit issue/fit.json --set output.folder=maps0 \
    --set fit.one_ring_rule.recentre=never
same_maps issue/maps0 issue/maps && pass "issue's population: the maps of \"never\"" ||
    fail "issue's population: maps differ:$bad"

capture rough2 0.3 0.7 '[{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}]'
grep -qE "$HINT|$REFIT" err.txt && fail "two rings: the one-ring rule moved or hinted" || pass "two rings: no hint"
[ "$(rule rough2 maps)" = "None" ] && pass "two rings: maps.json holds no one_ring_rule" ||
    fail "two rings: one_ring_rule $(rule rough2 maps)"
# two rings determine most pixels (66% here: those with alpha_x at its
# bound of 1 are left out), and their centre is near the truth's
t=$(truth_centre rough2)
/usr/bin/python3 -c "import json,sys; d=json.load(open('rough2/maps/maps.json'))['summary']['determined']; \
print('   two rings: determined', d, 'the truth\'s centre $t'); \
sys.exit(0 if d['pixels'] > 0.6 * 6400 and abs(d['mean_roughness'] / $t - 1) < 0.1 else 1)" &&
    pass "two rings: maps.json's determined pixels and their mean roughness" || fail "two rings: determined"
finish
