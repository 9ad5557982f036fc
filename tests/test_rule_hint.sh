#!/bin/sh
# The one-ring rule's hint (docs/fit.md, "The one-ring rule"): a one-ring
# capture of a material rougher, or sharper, than the rule's centre (0.35)
# is told the mean roughness of the pixels the capture determines, and that
# value, given back as fit.one_ring_rule.alpha, fits it better.
#   rough (alpha_y 0.3-0.7): the hinted centre within a factor 1.25 of the
#     truth's geometric mean; refitted with it, the relit error's p95 and
#     alpha_x's relative error p95 fall by a quarter at least (measured
#     0.77 -> 0.29 and 0.58 -> 0.40 at 100 x 100);
#   sharp (alpha_y 0.02-0.1): the hinted centre below the rule's by a
#     factor 1.5, and within a factor 1.6 of the truth's; refitted,
#     alpha_x's p95 falls by a fifth at least (2.5 -> 1.7);
#   two rings: no hint (no rule).
# Issue 3's own population gets none either (tests/test_fit_one_ring.sh).
# fit.one_ring_rule.alpha "auto" does what the hint says: on the rough
# capture it refits at the hinted centre, to maps identical to the --set's,
# and maps.json says which centre was applied and how it was chosen (with
# "align", the images registered once, by the first pass); on
# issue 3's population it keeps the rule's centre and its maps are the
# default run's.
. "$SRCDIR/tests/lib.sh"

HINT="roughness this capture determines"

# capture NAME ALPHA_Y_LO ALPHA_Y_HI RINGS: 80 x 80 pixels of the issue's
# population but for alpha_y, 1% noise, synthesised and fitted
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

# hinted: the centre the hint names in err.txt, or nothing
hinted() { sed -n 's/.*fit\.one_ring_rule\.alpha=\([0-9.e+-]*\) .*/\1/p' err.txt | head -1; }

# refit_at_hint NAME: shows the hint and the truth's centre, sets $a (the
# hinted centre) and $t (the truth's), and refits NAME at $a into
# NAME/maps2; fails where there is no hint
refit_at_hint() {
    grep "$HINT" err.txt
    a=$(hinted)
    t=$(truth_centre $1)
    echo "   $1: hinted centre $a, the truth's $t"
    [ -n "$a" ] || { fail "$1: no hint to re-centre the rule"; return 1; }
    run_ok "refit $1 at the hinted centre" "$SVBRDF" fit $1/fit.json --set output.folder=maps2 \
        --set fit.one_ring_rule.alpha="$a"
}

# p95s NAME: the relit error's and alpha_x's p95 at the rule's default
# (NAME/maps, in $r0 and $x0) and at the hinted centre (maps2: $r1, $x1)
p95s() {
    r0=$("$TOOLS/relight_check" $1/maps $1/truth --relight 2>&1 | p95)
    r1=$("$TOOLS/relight_check" $1/maps2 $1/truth --relight 2>&1 | p95)
    x0=$("$TOOLS/mapstat" relative $1/maps/alpha_x.exr $1/truth/alpha_x.exr 2>&1 | p95)
    x1=$("$TOOLS/mapstat" relative $1/maps2/alpha_x.exr $1/truth/alpha_x.exr 2>&1 | p95)
    echo "   $1: relit p95 $r0 -> $r1, alpha_x p95 $x0 -> $x1"
}

ONE='[{"theta_i": 45, "n": 20, "phi0": 5}]'

capture rough 0.3 0.7 "$ONE"
if refit_at_hint rough; then
    grep -q "$HINT" err.txt && fail "rough: the hint again at its own centre"
    awk -v a="$a" -v t="$t" 'BEGIN { exit !(a < 1.25 * t && a > t / 1.25) }' &&
        pass "rough: the hinted centre within a factor 1.25 of the truth's" ||
        fail "rough: hinted centre $a, the truth's $t"
    # maps.json's summary gives it to scripts (docs/maps.md, "summary")
    /usr/bin/python3 -c "import json,sys; d=json.load(open('rough/maps/maps.json'))['summary']['determined']; \
sys.exit(0 if d['mean_roughness'] == float('$a') and 0.05 * 6400 < d['pixels'] < 6400 else 1)" &&
        pass "rough: maps.json's summary holds the hinted centre" || fail "rough: maps.json's determined"
    p95s rough
    awk -v a="$r0" -v b="$r1" 'BEGIN { exit !(b <= 0.75 * a) }' &&
        pass "rough: relit p95 down by a quarter at the hinted centre" || fail "rough: relit p95 $r0 -> $r1"
    awk -v a="$x0" -v b="$x1" 'BEGIN { exit !(b <= 0.75 * a) }' &&
        pass "rough: alpha_x p95 down by a quarter" || fail "rough: alpha_x p95 $x0 -> $x1"
fi

# auto: the same centre, the same maps as the --set of the hint's value
# (every map file byte for byte); maps.json names the centre applied
# (docs/maps.md, "one_ring_rule")
if [ -n "$a" ]; then
    run_ok "rough: fit with alpha auto" "$SVBRDF" fit rough/fit.json --set output.folder=maps_auto \
        --set fit.one_ring_rule.alpha=auto
    grep -q "one_ring_rule.alpha \"auto\": .* every pixel is fitted again with the rule centred on $a," err.txt &&
        pass "rough: auto refits at the hinted centre $a" || fail "rough: auto said: $(grep auto err.txt)"
    grep -q "centres the rule on it instead" err.txt && fail "rough: auto still hints" ||
        pass "rough: no hint after auto's refit"
    bad=
    for f in rough/maps2/*.exr; do cmp -s "$f" "rough/maps_auto/$(basename "$f")" || bad="$bad $(basename "$f")"; done
    [ -z "$bad" ] && pass "rough: auto's maps identical to the refit at the hinted centre" ||
        fail "rough: auto's maps differ:$bad"
    /usr/bin/python3 -c "import json,sys; r=[json.load(open('rough/%s/maps.json' % d))['one_ring_rule'] for d in ('maps', 'maps2', 'maps_auto')]; \
print('   one_ring_rule:', r); \
sys.exit(0 if r == [{'alpha': 0.35, 'weight': 1, 'auto': False}, {'alpha': float('$a'), 'weight': 1, 'auto': False}, \
{'alpha': float('$a'), 'weight': 1, 'auto': True}] else 1)" &&
        pass "rough: maps.json's one_ring_rule names the centre applied" || fail "rough: maps.json's one_ring_rule"
    # with "align", the refit reads the images through the first pass's
    # warps: registered once (ECC's line per image, 19), and the maps are
    # those of the --set at the centre the refit took, with the same
    # registration (ECC cannot match these random pixels well: its
    # failures are let through, leaving the warps as they come)
    ALIGN="--set align.model=translation --set align.min_correlation=0.01 --set align.on_failure=skip"
    run_ok "rough: auto, aligned" "$SVBRDF" fit rough/fit.json --set output.folder=maps_auto_al \
        --set fit.one_ring_rule.alpha=auto $ALIGN
    v=$(sed -n 's/.*every pixel is fitted again with the rule centred on \([0-9.]*\),.*/\1/p' err.txt)
    n=$(grep -c '^align: inputs\[' err.txt)
    [ -n "$v" ] && [ "$n" -eq 19 ] && grep -q "^fit: the images registered as the first pass registered them" err.txt &&
        pass "rough: auto, aligned: registered once ($n images), refitted at $v" ||
        fail "rough: auto, aligned: centre '$v', $n ECC lines"
    run_ok "rough: aligned, at auto's centre" "$SVBRDF" fit rough/fit.json --set output.folder=maps_al \
        --set fit.one_ring_rule.alpha="$v" $ALIGN
    bad=
    for f in rough/maps_al/*.exr rough/maps_al/warps.json; do
        cmp -s "$f" "rough/maps_auto_al/$(basename "$f")" || bad="$bad $(basename "$f")"
    done
    [ -z "$bad" ] && pass "rough: auto's aligned maps and warps identical to the --set's" ||
        fail "rough: auto, aligned: differ:$bad"
fi

capture sharp 0.02 0.1 "$ONE"
if refit_at_hint sharp; then
    awk -v a="$a" -v t="$t" 'BEGIN { exit !(a < 0.35 / 1.5 && a < 1.6 * t && a > t / 1.6) }' &&
        pass "sharp: the hinted centre below the rule's, within a factor 1.6 of the truth's" ||
        fail "sharp: hinted centre $a, the truth's $t"
    p95s sharp   # the relit p95 is reported only: it grows (docs/fit.md)
    awk -v a="$x0" -v b="$x1" 'BEGIN { exit !(b <= 0.8 * a) }' &&
        pass "sharp: alpha_x p95 down by a fifth" || fail "sharp: alpha_x p95 $x0 -> $x1"
fi

# issue 3's population: its determined pixels lie near 0.35, and auto
# keeps it: no second pass, the default run's maps
capture issue 0.05 0.5 "$ONE"
run_ok "issue's population: fit with alpha auto" "$SVBRDF" fit issue/fit.json --set output.folder=maps_auto \
    --set fit.one_ring_rule.alpha=auto
grep 'one_ring_rule.alpha "auto"' err.txt
grep -q 'one_ring_rule.alpha "auto": .* within a factor 1.5 of 0.35: the rule stays centred there, no second pass' err.txt &&
    [ "$(grep -c '^fit: .* pixels in ' err.txt)" -eq 1 ] &&
    pass "issue's population: auto keeps the centre, one pass" || fail "issue's population: auto said: $(grep auto err.txt)"
bad=
for f in issue/maps/*.exr; do cmp -s "$f" "issue/maps_auto/$(basename "$f")" || bad="$bad $(basename "$f")"; done
[ -z "$bad" ] && pass "issue's population: auto's maps are the default run's" || fail "issue's population: maps differ:$bad"

capture rough2 0.3 0.7 '[{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}]'
grep -q "$HINT" err.txt && fail "two rings: a hint about the one-ring rule" || pass "two rings: no hint"
# two rings determine most pixels (66% here: those with alpha_x at its
# bound of 1 are left out), and their centre is near the truth's
t=$(truth_centre rough2)
/usr/bin/python3 -c "import json,sys; d=json.load(open('rough2/maps/maps.json'))['summary']['determined']; \
print('   two rings: determined', d, 'the truth\'s centre $t'); \
sys.exit(0 if d['pixels'] > 0.6 * 6400 and abs(d['mean_roughness'] / $t - 1) < 0.1 else 1)" &&
    pass "two rings: maps.json's determined pixels and their mean roughness" || fail "two rings: determined"
finish
