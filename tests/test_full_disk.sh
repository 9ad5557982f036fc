#!/bin/sh
# A full disk during output (issue 7), simulated by a file-size limit
# (ulimit -f, 1024-byte blocks in bash, 512 in POSIX sh: either is below the
# RGB maps and above one stored band): the fit stops with a message naming
# the file, leaves nothing under a final name, keeps the finished bands,
# and `--resume`, once the limit is gone, finishes with outputs identical,
# byte for byte, to an uninterrupted run.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 128, "height": 128, "seed": 6, "rings": [{"theta_i": 45, "n": 8}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "uninterrupted fit" "$SVBRDF" fit --quiet --tile 4 --out ref c/fit.json
(
    ulimit -f 150
    "$SVBRDF" fit --quiet --tile 4 --out out c/fit.json >full.out 2>full.err
)
rc=$?
cat full.err
[ $rc -ne 0 ] && grep -q "File too large" full.err && pass "the full disk stops the run: exit $rc" ||
    fail "the full disk should stop the run with 'File too large' (exit $rc)"
left=$(find out -type f ! -name '*.partial' ! -path '*/.svbrdf-bands/*' | head -3)
[ -z "$left" ] && pass "nothing under a final name" || fail "final outputs left: $left"
n=$(ls out/.svbrdf-bands/band_*.bin 2>/dev/null | wc -l)
[ "$n" -gt 0 ] && pass "$n finished bands kept" || fail "no finished band kept"
run_ok "resume without the limit" "$SVBRDF" fit --tile 4 --out out --resume c/fit.json
grep "resumed" err.txt
same=1
for f in ref/*; do cmp -s "$f" "out/$(basename "$f")" || { same=0; echo "differs: $f"; }; done
[ $same = 1 ] && pass "outputs identical to the uninterrupted run" || fail "outputs differ"
finish
