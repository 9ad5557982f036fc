#!/bin/sh
# A fit killed with SIGKILL in the middle and started again with --resume
# finishes with outputs identical, byte for byte, to an uninterrupted run;
# --resume with nothing to resume, or after a change of the configuration,
# is refused; a finished run leaves no band files behind.  A fit stopped
# by SIGTERM says how many bands it keeps, removes the folder's lock file,
# ends by the signal, and resumes to the same outputs.  A synth stopped by SIGTERM stops at its next band,
# removes its unfinished files and its lock, leaves the capture that was
# in its folder as it was, says so, and ends by the signal; stopped twice,
# it ends at once, and a later synth replaces what it left.  A one-ring
# fit of a material rougher than the rule's centre, which is fitted again
# centred on it (fit.one_ring_rule.recentre), killed in its first pass,
# between its passes or in its refit, resumes to the outputs of an
# uninterrupted one.
. "$SRCDIR/tests/lib.sh"

# same_as_whole DIR [WHOLE]: DIR holds the uninterrupted run's files
# (WHOLE/, by default whole/), each identical byte for byte, and no other
same_as_whole() {
    sw=0 ref=${2:-whole}
    for f in "$ref"/*; do
        cmp -s "$f" "$1/$(basename "$f")" || { sw=1; echo "   differs: $f"; }
    done
    [ "$(ls "$ref" | wc -l)" -eq "$(ls "$1" | wc -l)" ] || sw=1
    return $sw
}

# bands_kept DIR: the band files DIR/.svbrdf-bands holds
bands_kept() { ls "$1/.svbrdf-bands" 2>/dev/null | grep -c '^band_.*\.bin$'; }

cat >s.json <<'JSON'
{"scene": "disc", "width": 64, "height": 96, "noise": {"relative": 0.01},
 "rings": [{"theta_i": 45, "n": 20}], "output": {"folder": "c"}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "uninterrupted fit" "$SVBRDF" fit --quiet --tile 4 --out whole c/fit.json
[ -d whole/.svbrdf-bands ] && fail "a finished run left band files" || pass "no band files after a finished run"

"$SVBRDF" fit --quiet --tile 4 --out cut c/fit.json >/dev/null 2>&1 &
pid=$!
# wait until some bands, not all, are stored, then kill without warning
n=0
for i in $(seq 1 600); do
    n=$(ls cut/.svbrdf-bands 2>/dev/null | grep -c '^band_.*\.bin$')
    [ "$n" -ge 5 ] && break
    sleep 0.05
done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
n=$(ls cut/.svbrdf-bands 2>/dev/null | grep -c '^band_.*\.bin$')
if [ "$n" -ge 1 ] && [ "$n" -lt 24 ]; then pass "killed with $n of 24 bands stored"; else fail "kill came at the wrong time ($n bands)"; fi
[ -f cut/maps.json ] && fail "maps.json exists after the kill" || pass "no manifest after the kill"
ls cut/*.exr >/dev/null 2>&1 && fail "a final-named map exists after the kill" || pass "no final-named map after the kill"

run_ok "resume" "$SVBRDF" fit --tile 4 --out cut --resume c/fit.json
grep -q "resumed: $n band" err.txt && pass "resume reused the $n stored bands" || fail "resume did not reuse the bands"
same_as_whole cut && pass "every output identical to the uninterrupted run" || fail "outputs differ"

# A fit stopped by a signal (SIGTERM here: a background job of a script
# ignores SIGINT, which the fit leaves ignored) says how many bands it
# keeps and that --resume fits the rest, and ends by that signal
"$SVBRDF" fit --quiet --tile 4 --out term c/fit.json >/dev/null 2>term.txt &
pid=$!
for i in $(seq 1 600); do
    [ "$(ls term/.svbrdf-bands 2>/dev/null | grep -c '^band_.*\.bin$')" -ge 3 ] && break
    sleep 0.05
done
kill -TERM $pid 2>/dev/null
wait $pid
st=$?
k=$(ls term/.svbrdf-bands 2>/dev/null | grep -c '^band_.*\.bin$')
[ $st -eq 143 ] && pass "stopped by SIGTERM: status 143" || fail "stopped by SIGTERM: status $st"
# the count said is the bands stored when it stopped (one file a band; one
# fewer where the signal fell between a band's file and its count)
said=$(sed -n 's/^svbrdf fit: interrupted by SIGTERM after \([0-9]*\) of 24 bands: they are kept in term\/.svbrdf-bands; the same command with --resume fits only the rest$/\1/p' term.txt)
[ -n "$said" ] && { [ "$said" -eq "$k" ] || [ "$said" -eq $((k - 1)) ]; } &&
    pass "SIGTERM: the message names the $k bands kept and --resume" || fail "SIGTERM: message '$(cat term.txt)' ($k bands stored)"
[ -f term/maps.json ] && fail "maps.json after SIGTERM" || pass "no manifest after SIGTERM"
[ -e term/.svbrdf-lock ] && fail "the folder's lock file left after SIGTERM" || pass "no lock file after SIGTERM"
run_ok "resume after SIGTERM" "$SVBRDF" fit --tile 4 --out term --resume c/fit.json
grep -q "resumed: $k band" err.txt && pass "resume after SIGTERM reused the $k bands" || fail "resume after SIGTERM: $(grep resumed err.txt)"
same_as_whole term && pass "after SIGTERM and --resume, every output identical to the uninterrupted run" ||
    fail "outputs differ after SIGTERM"
# a run that ends is silent: no word of an interruption
grep -q "interrupted by" err.txt && fail "a finished run spoke of a signal" || pass "a finished run says nothing of a signal"

expect_error "resume with nothing to resume" fresh "--resume: nothing to resume" "$SVBRDF" fit --quiet --out fresh --resume c/fit.json
killed_after_bands cut2 2 "$SVBRDF" fit --quiet --tile 4 --out cut2 c/fit.json
"$SVBRDF" fit --quiet --tile 8 --out cut2 --resume c/fit.json >/dev/null 2>err.txt
[ $? -ne 0 ] && grep -q "had another configuration, band height" err.txt &&
    pass "resume with another band height is refused" || fail "resume with another band height"

# wait_for PATTERN FILE N STEP: until a line of FILE matches PATTERN, at
# most N looks STEP seconds apart
wait_for() {
    for i in $(seq 1 $3); do
        grep -q "$1" "$2" && return 0
        sleep $4
    done
    return 1
}

# synth into the folder of capture c, bigger (150 bands of 4 rows), stopped
# once its first band is done (its progress line says so)
cp -r c c_before
"$SVBRDF" synth --progress 0.001 --set width=400 --set height=600 --set tile.rows=4 s.json >/dev/null 2>sterm.txt &
pid=$!
wait_for "^synth: band 1/150" sterm.txt 600 0.05
kill -TERM $pid 2>/dev/null
wait $pid
st=$?
[ $st -eq 143 ] && pass "synth stopped by SIGTERM: status 143" || fail "synth stopped by SIGTERM: status $st"
grep -q "^svbrdf synth: SIGTERM: stopping after this band (the same signal again: at once)$" sterm.txt &&
    grep -q "^svbrdf synth: interrupted by SIGTERM after [1-9][0-9]* of 150 bands: its unfinished files are removed, and 'c' holds what it held before$" sterm.txt &&
    pass "synth: the stop is said, and what it leaves" || fail "synth after SIGTERM said: $(cat sterm.txt)"
left=$(find c -name '*.partial' -o -name .svbrdf-lock | head -3)
[ -z "$left" ] && pass "synth after SIGTERM: no unfinished file, no lock" || fail "synth after SIGTERM left $left"
diff -r c_before c >/dev/null && pass "synth after SIGTERM: the earlier capture untouched" ||
    fail "synth after SIGTERM changed the earlier capture: $(diff -rq c_before c | head -3)"

# the same signal twice ends the synth at once, inside its band (bands of
# 200 rows of 800 pixels: some 1.4 s each, where the second signal follows
# the first's line within 50 ms): no closing line, the .partial files
# left, the earlier capture's own files as they were; a later synth into
# the folder replaces what it left (docs/synth.md)
"$SVBRDF" synth --progress 0.001 --set width=800 --set height=800 --set tile.rows=200 s.json >/dev/null \
    2>stwice.txt &
pid=$!
wait_for "^synth: band 1/4" stwice.txt 600 0.05
kill -TERM $pid 2>/dev/null
wait_for "stopping after this band" stwice.txt 100 0.01
kill -TERM $pid 2>/dev/null
wait $pid
st=$?
[ $st -eq 143 ] && pass "synth stopped by SIGTERM twice: status 143" || fail "synth stopped twice: status $st"
grep -q "interrupted by" stwice.txt && fail "synth stopped twice finished its band: $(cat stwice.txt)" ||
    pass "synth stopped twice: ended at once, inside the band"
[ -n "$(find c -name '*.partial' | head -1)" ] && pass "synth stopped twice: its .partial files left" ||
    fail "synth stopped twice: no .partial file (did it end at once?)"
diff -r -x '*.partial' -x .svbrdf-lock c_before c >/dev/null &&
    pass "synth stopped twice: the earlier capture's files untouched" ||
    fail "synth stopped twice changed the earlier capture: $(diff -rq -x '*.partial' c_before c | head -3)"
run_ok "synth again into the folder" "$SVBRDF" synth --quiet s.json
left=$(find c -name '*.partial' | head -3)
[ -z "$left" ] && pass "synth again: what the stopped one left is replaced" || fail "synth again left $left"

# a material rougher than the one-ring rule's centre (tilted normals,
# alpha_y 0.3-0.7: a refit, fit.one_ring_rule.recentre, docs/fit.md): two
# passes of 50 bands, each a checkpoint of its own (the refit's key names
# its centre), killed in either and resumed
rough_capture r 200 200
run_ok "uninterrupted fit, refitted" "$SVBRDF" fit --tile 4 --out rwhole r/fit.json
grep -q 'every pixel is fitted again with the rule centred on' err.txt &&
    pass "rough: refitted" || fail "rough: no refit said: $(grep determines err.txt)"
# killed_in_pass DIR PASS: a fit of r into DIR, killed (SIGKILL) once its
# pass PASS (1: the key without a centre, 2: with one) has stored 3 bands
# (the key is read before the bands are counted: the refit clears the
# first pass's bands, kept until then, before it writes its key)
pass_of() { if grep -q ' alpha=' $1/.svbrdf-bands/run.key 2>/dev/null; then p=2; else p=1; fi; }
killed_in_pass() {
    "$SVBRDF" fit --quiet --tile 4 --out $1 r/fit.json >/dev/null 2>&1 &
    kpid=$!
    for i in $(seq 1 2000); do
        pass_of $1
        [ $p -eq $2 ] && [ "$(bands_kept $1)" -ge 3 ] && break
        sleep 0.01
    done
    kill -9 $kpid 2>/dev/null
    wait $kpid 2>/dev/null
    pass_of $1
    kept=$(bands_kept $1)
    [ $p -eq $2 ] && [ "$kept" -ge 1 ] && [ "$kept" -lt 50 ] && pass "rough: killed in pass $2 with $kept of 50 bands" ||
        fail "rough: the kill came at the wrong time (pass $p, $kept bands; pass $2 wanted)"
}
killed_in_pass rcut1 1
run_ok "rough: resume from the first pass" "$SVBRDF" fit --tile 4 --out rcut1 --resume r/fit.json
grep -q "resumed: $kept band" err.txt && grep -q 'every pixel is fitted again' err.txt &&
    pass "rough: the first pass resumed, then refitted" || fail "rough: resume of the first pass: $(grep -E 'resumed|determines' err.txt)"
same_as_whole rcut1 rwhole && pass "rough, resumed from its first pass: every output identical" ||
    fail "rough, resumed from its first pass: outputs differ"
killed_in_pass rcut2 2
run_ok "rough: resume in the refit" "$SVBRDF" fit --tile 4 --out rcut2 --resume r/fit.json
grep -q 'was fitting every pixel again with the one-ring rule centred on .*: it goes on there' err.txt &&
    grep -q "resumed: $kept band" err.txt &&
    pass "rough: the refit resumed where it stopped, the first pass not fitted again" ||
    fail "rough: resume in the refit said: $(cat err.txt)"
same_as_whole rcut2 rwhole && pass "rough, resumed in its refit: every output identical" ||
    fail "rough, resumed in its refit: outputs differ"
# killed between the passes (as soon as the refit is announced, while the
# second pass sets up): the first pass's 50 bands are still kept, and a
# resume reuses them all, then refits (where the kill came late, in the
# refit itself, the resume is that of one stopped in its refit)
"$SVBRDF" fit --tile 4 --out rcut3 r/fit.json >/dev/null 2>rcut3.txt &
kpid=$!
wait_for 'every pixel is fitted again' rcut3.txt 3000 0.005
kill -9 $kpid 2>/dev/null
wait $kpid 2>/dev/null
kept=$(bands_kept rcut3)
run_ok "rough: resume after a kill between the passes" "$SVBRDF" fit --tile 4 --out rcut3 --resume r/fit.json
if grep -q 'goes on there' err.txt; then
    echo "   the kill came in the refit ($kept bands of it kept)"
else
    [ "$kept" -eq 50 ] && grep -q "resumed: 50 bands" err.txt && grep -q 'every pixel is fitted again' err.txt &&
        pass "rough: killed between the passes, all 50 bands of the first reused, then refitted" ||
        fail "rough: killed between the passes ($kept bands kept): $(grep -E 'resumed|again' err.txt)"
fi
same_as_whole rcut3 rwhole && pass "rough, killed between the passes and resumed: every output identical" ||
    fail "rough, killed between the passes: outputs differ"
finish
