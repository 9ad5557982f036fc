#!/bin/sh
# The ready-to-run configurations of configs/: two-rings-synth.json renders
# the recommended rig's capture, and its fit determines the roughness
# (alpha_x, alpha_y median within 1%, p95 within 5%: two rings); my-rig.json,
# the template for a capture of one's own, fits those same photographs
# renamed as a camera names them (photos/IMG_1.png ... IMG_20.png, taken in
# natural order) once its second ring's phi0 is set, checked first by
# --dry-run, to the same accuracy: to the maps of synth's own fit.json, byte
# for byte. (demo.json and demo-synth.json:
# tests/test_demo.sh.) And every file in configs/ is one of these.
. "$SRCDIR/tests/lib.sh"

for f in "$SRCDIR"/configs/*.json; do
    case $(basename "$f") in
        demo.json|demo-synth.json|two-rings-synth.json|my-rig.json) ;;
        *) fail "configs/$(basename "$f") is run by no test" ;;
    esac
done

mkdir -p configs
cp "$SRCDIR/configs/two-rings-synth.json" configs/
run_ok "synth configs/two-rings-synth.json" "$SVBRDF" synth --quiet configs/two-rings-synth.json
run_ok "fit out/two-rings/fit.json" "$SVBRDF" fit --quiet out/two-rings/fit.json
for q in alpha_x alpha_y; do
    "$TOOLS/mapstat" relative out/two-rings/maps/$q.exr out/two-rings/truth/$q.exr --median-max 0.01 --p95-max 0.05 &&
        pass "two-rings-synth: $q" || fail "two-rings-synth: $q"
done

mkdir -p rig/photos
k=0
while [ $k -lt 20 ]; do
    cp out/two-rings/capture_$(printf %02d $k).png rig/photos/IMG_$((k + 1)).png
    k=$((k + 1))
done
cp "$SRCDIR/configs/my-rig.json" rig/
cd rig || exit 99
run_ok "my-rig.json --dry-run" "$SVBRDF" fit my-rig.json --set 'rings[1].phi0=9' --dry-run
grep -q "fit: dry run: the configuration, the 20 inputs' headers, .* would be fitted into maps" "$work/err.txt" &&
    pass "my-rig.json --dry-run: in order" || fail "my-rig.json --dry-run: $(tail -1 "$work/err.txt")"
run_ok "fit my-rig.json" "$SVBRDF" fit --quiet my-rig.json --set 'rings[1].phi0=9'
for q in alpha_x alpha_y; do
    "$TOOLS/mapstat" relative maps/$q.exr ../out/two-rings/truth/$q.exr --median-max 0.01 --p95-max 0.05 &&
        pass "my-rig.json: $q" || fail "my-rig.json: $q"
done
same_maps ../out/two-rings/maps maps "my-rig.json against synth's fit.json"
[ -s maps/report.html ] && [ -s maps/viewer.html ] && pass "my-rig.json: report.html and viewer.html beside the maps" ||
    fail "my-rig.json: no report"
cd .. || exit 99
finish
