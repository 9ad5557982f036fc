#!/bin/sh
# Several processes (issue 5): built with MPI, `mpirun -np 2 svbrdf fit`
# splits the bands between two ranks (band b to rank b mod 2, each on its
# own device), rank 0 receives them in order and writes: the outputs are
# byte-identical to a single-process run; a failing rank ends the job with
# a message naming it and no output; other commands and --resume refuse to
# run under mpirun; a one-ring fit recentred (fit.one_ring_rule.recentre)
# refits on every rank alike.  Skipped when svbrdf is built without MPI or mpirun is
# missing.  (The plain binary runs here: LeakSanitizer would report Open
# MPI's own allocations.)
. "$SRCDIR/tests/lib.sh"

if ! "$SVBRDF_BIN" --version | grep -q "^MPI: yes" || ! command -v mpirun >/dev/null; then
    echo "SKIP: svbrdf built without MPI, or no mpirun (scripts/install-deps.sh installs Open MPI)"
    exit 77
fi
OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_ALLOW_RUN_AS_ROOT OMPI_ALLOW_RUN_AS_ROOT_CONFIRM
MPIRUN="mpirun -np 2 --oversubscribe"

cat >s.json <<'JSON'
{"scene": "population", "width": 40, "height": 30, "seed": 12, "rings": [{"theta_i": 45, "n": 12}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr", "png"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit as one process, 7-row bands" "$SVBRDF" fit --quiet c/fit.json --out one --tile 7
run_ok "fit as two ranks, 7-row bands" $MPIRUN "$SVBRDF_BIN" fit c/fit.json --out two --tile 7
grep -q "2 processes (mpirun)" err.txt && pass "rank 0 says the bands are split" || fail "no word of the split"
bad=
n=0
for f in one/*.exr one/*.png; do
    n=$((n + 1))
    cmp -s "$f" "two/$(basename "$f")" || bad="$bad $(basename "$f")"
done
[ -z "$bad" ] && [ $n -gt 20 ] && pass "all $n outputs byte-identical to the single-process run" ||
    fail "outputs differ:$bad"
cmp -s one/maps.json two/maps.json && pass "maps.json identical" || fail "maps.json differs"

# a material rougher than the one-ring rule's centre, which the fit
# refits centred on it (fit.one_ring_rule.recentre): rank 0 alone counts
# the pixels, and every rank refits at the centre it names, or none does;
# the outputs are the single process's
rough_capture r 40 30
run_ok "rough: fit as one process" "$SVBRDF" fit r/fit.json --out rone --tile 7
grep -q 'every pixel is fitted again' err.txt && pass "rough: one process refits" || fail "rough: one process: no refit"
run_ok "rough: fit as two ranks" $MPIRUN "$SVBRDF_BIN" fit r/fit.json --out rtwo --tile 7
grep -q 'every pixel is fitted again' err.txt && pass "rough: two ranks refit" || fail "rough: two ranks: no refit"
bad=
for f in rone/*.exr rone/maps.json; do
    cmp -s "$f" "rtwo/$(basename "$f")" || bad="$bad $(basename "$f")"
done
[ -z "$bad" ] && pass "rough, refitted: every output of the two ranks identical to the single process's" ||
    fail "rough, refitted: outputs differ:$bad"

expect_error "a rank whose device is not there" bad "rank 1 of 2" \
    $MPIRUN "$SVBRDF_BIN" fit c/fit.json --out bad --device 0,99
expect_error "synth under mpirun" nothing "under mpirun only \`svbrdf fit\` runs" \
    $MPIRUN "$SVBRDF_BIN" synth s.json
expect_error "--resume under mpirun" res "not under mpirun" \
    $MPIRUN "$SVBRDF_BIN" fit c/fit.json --out res --resume
finish
