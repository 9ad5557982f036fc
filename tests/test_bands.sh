#!/bin/sh
# Band boundaries (issue 4): a capture fitted (the whole fit, two loops) in
# bands of 7 rows and in one band gives identical maps, byte for byte, on
# the same device; so does a tiling of the device work forced by
# device_memory_limit_mb (tests/test_device_memory.sh checks the retry).
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 40, "height": 30, "seed": 8, "rings": [{"theta_i": 45, "n": 8}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr", "png"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit in 7-row bands" "$SVBRDF" fit --tile 7 --out b7 c/fit.json
grep -o "[0-9]*-row bands" err.txt
run_ok "fit in one band" "$SVBRDF" fit --tile 30 --out b30 c/fit.json
grep -o "[0-9]*-row bands" err.txt
n=0 same=1
for f in b30/*; do
    n=$((n + 1))
    cmp -s "$f" "b7/$(basename "$f")" || { same=0; echo "differs: $(basename "$f")"; }
done
[ $n -gt 20 ] && [ $same = 1 ] && pass "$n outputs identical" || fail "outputs differ between band heights"
finish
