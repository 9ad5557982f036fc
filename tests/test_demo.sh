#!/bin/sh
# The README's main job: `svbrdf fit configs/demo.json` on the bundled demo
# capture (demo/). First, the bundled capture is what its recipe makes:
# `svbrdf synth configs/demo-synth.json` writes the same 20 photographs (the
# same codes: the PNGs' compression may differ) and the same ground truth,
# maps and manifest, so a change to the model or the synthesiser that left
# demo/ stale shows here. Then the main job runs, writes the maps, the
# manifest, report.html and viewer.html, and fits what one ring determines
# (docs/fit.md, "What one ring can and cannot tell"): phi_a where the disc
# is anisotropic, the normal, and the photographs themselves; ks and the
# roughnesses are not determined by one ring and are not asserted.
. "$SRCDIR/tests/lib.sh"

mkdir -p configs
cp "$SRCDIR/configs/demo-synth.json" configs/
run_ok "synth configs/demo-synth.json" "$SVBRDF" synth --quiet configs/demo-synth.json
bad=
for f in "$SRCDIR"/demo/capture_*.png; do
    b=$(basename "$f")
    "$TOOLS/image_rows" "$f" >bundled.txt && "$TOOLS/image_rows" "demo/$b" >made.txt &&
        cmp -s bundled.txt made.txt || bad="$bad $b"
done
n=$(ls "$SRCDIR"/demo/capture_*.png | wc -l)
[ "$n" -eq 20 ] && [ -z "$bad" ] && pass "bundled demo: its $n photographs are what the recipe makes" ||
    fail "bundled demo: $n photographs, differing from the recipe's:$bad"
bad=
for f in "$SRCDIR"/demo/truth/*; do
    b=$(basename "$f")
    case $b in
    *.png) "$TOOLS/image_rows" "$f" >bundled.txt && "$TOOLS/image_rows" "demo/truth/$b" >made.txt &&
        cmp -s bundled.txt made.txt || bad="$bad $b" ;;
    *) cmp -s "$f" "demo/truth/$b" || bad="$bad $b" ;;
    esac
done
for f in demo/truth/*; do
    [ -e "$SRCDIR/demo/truth/$(basename "$f")" ] || bad="$bad $(basename "$f") (not bundled)"
done
[ -z "$bad" ] && pass "bundled demo: its ground truth and manifest are the recipe's" ||
    fail "bundled demo: ground truth differs from the recipe's:$bad"

run_ok "the main job: svbrdf fit configs/demo.json" "$SVBRDF" fit "$SRCDIR/configs/demo.json" --out out
cat out.txt err.txt | grep -q "maps written to .*/out (manifest .*/out/maps.json)" &&
    pass "the main job says where the maps went" ||
    fail "the main job does not say where the maps went: $(tail -1 out.txt)"
missing=
for f in maps.json report.html viewer.html kd.exr ks.exr alpha_x.exr alpha_y.exr phi_a.exr normal.exr flags.exr \
    sigma_alpha_x.exr sigma_relight.exr kd.png normal.png; do
    [ -s "out/$f" ] || missing="$missing $f"
done
[ -z "$missing" ] && pass "the main job wrote the maps, the manifest, the report and the viewer" ||
    fail "the main job did not write:$missing"
# the disc is anisotropic (3:1) inside, round outside: phi_a where it means
# something (measured 0.013 deg median, 0.042 p95)
"$TOOLS/mapstat" angle-pi out/phi_a.exr demo/truth/phi_a.exr --where demo/truth/anisotropy.exr 1.25 1000 \
    --median-max 0.05 --p95-max 0.15 && pass "demo: phi_a on the brushed disc" || fail "demo: phi_a on the brushed disc"
# measured 0.020 deg median, 0.10 p95
"$TOOLS/mapstat" normal out/normal.exr demo/truth/normal.exr --median-max 0.1 --p95-max 0.3 &&
    pass "demo: the normal" || fail "demo: the normal"
# the photographs, re-rendered, within the noise (0.5%; measured 0.20% median, 0.28% p95)
"$TOOLS/relight_check" out demo/truth --rings "$SRCDIR/configs/demo.json" --median-max 0.004 --p95-max 0.006 &&
    pass "demo: the fitted maps re-render the photographs within the noise" ||
    fail "demo: the fitted maps do not re-render the photographs within the noise"
finish
