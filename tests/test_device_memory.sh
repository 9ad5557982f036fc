#!/bin/sh
# A device that runs out of memory (issue 7), forced by device_memory_limit_mb:
# the fit says so, retries with tiles half the size until they fit, and
# writes maps identical, byte for byte, to a run without the cap; a cap too
# small for the smallest tile (256 pixels) stops the run with the message
# and no output under a final name.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 32, "height": 32, "seed": 4, "rings": [{"theta_i": 45, "n": 8}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
sed 's/"folder":[[:space:]]*"maps"/"folder": "free"/' c/fit.json >c/free.json
sed 's/"folder":[[:space:]]*"maps"/"folder": "capped"/; s/^{/{"device_memory_limit_mb": 0.15,/' c/fit.json >c/capped.json
sed 's/"folder":[[:space:]]*"maps"/"folder": "tiny"/; s/^{/{"device_memory_limit_mb": 0.01,/' c/fit.json >c/tiny.json
run_ok "fit without a cap" "$SVBRDF" fit c/free.json
run_ok "fit with a 0.15 MiB device" "$SVBRDF" fit c/capped.json
grep "ran out of memory" err.txt
n=$(grep -c "ran out of memory with tiles of .* retrying with" err.txt)
[ "$n" -eq 2 ] && pass "two retries said (1024 -> 512 -> 256 pixels)" || fail "expected two retries, saw $n"
same=1
for f in c/free/*.exr c/free/*.png; do cmp -s "$f" "c/capped/$(basename "$f")" || { same=0; echo "differs: $f"; }; done
[ $same = 1 ] && pass "maps identical with and without the cap" || fail "maps differ with the cap"
expect_error "a cap below the smallest tile" c/tiny "exceed device_memory_limit_mb 0.01" "$SVBRDF" fit c/tiny.json
finish
