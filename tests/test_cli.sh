#!/bin/sh
# The command line: help and version of every subcommand, the device list,
# command-line overrides of the config, and results that do not depend on
# how the image is cut into bands.
. "$SRCDIR/tests/lib.sh"

for cmd in "" devices synth inspect fit align render compare; do
    if "$SVBRDF" $cmd --help >help.txt 2>&1 && grep -q "usage: svbrdf" help.txt; then
        pass "svbrdf $cmd --help"
    else
        fail "svbrdf $cmd --help"
    fi
    if "$SVBRDF" $cmd --version >ver.txt 2>&1 && grep -q "^svbrdf [0-9]" ver.txt; then
        pass "svbrdf $cmd --version"
    else
        fail "svbrdf $cmd --version"
    fi
done
"$SVBRDF" frobnicate >/dev/null 2>err.txt
[ $? -eq 2 ] && grep -q "unknown command 'frobnicate'\$" err.txt && pass "unknown command, none near it" ||
    fail "unknown command"
# a misspelt command or option is refused (status 2) naming the one it
# likely misspells (src/spell.c): one edit in three letters at most, no tie
# (compare's --devics is as near --device, which its --help names, as
# --devices); an option the command takes but given no value says so
refused() {   # DESCRIPTION "FIRST LINE OF STDERR" ARGS...
    desc=$1 want=$2
    shift 2
    "$SVBRDF" "$@" >/dev/null 2>err.txt
    st=$?
    got=$(head -1 err.txt)
    [ $st -eq 2 ] && [ "$got" = "$want" ] && pass "$desc: '$got'" || fail "$desc: status $st, '$got', want '$want'"
}
refused "a misspelt command" "svbrdf: unknown command 'fitt' (did you mean fit?)" fitt x.json
refused "a command, letters swapped" "svbrdf: unknown command 'exprot' (did you mean export?)" exprot maps
refused "a misspelt option" "svbrdf fit: unknown option '--devcie' (did you mean --device?)" fit x.json --devcie 0
refused "an option every command takes" "svbrdf devices: unknown argument '--hepl' (did you mean --help?)" devices --hepl
refused "render's option" "svbrdf render: unexpected argument '--ligth' (did you mean --light?)" render maps --ligth 30 0
refused "a tie: no guess" "svbrdf compare: unexpected argument '--devics'" compare c.json --devics 0,1
refused "an option without its value" "svbrdf report: unexpected argument '--out' (it needs a value)" report maps --out
# svbrdf help COMMAND: the command's own --help, on stdout, exit 0; a
# misspelt command is refused as the tool refuses it
for c in fit synth render devices; do
    "$SVBRDF" help $c >help_word.txt 2>&1 && "$SVBRDF" $c --help >help_opt.txt 2>&1 &&
        cmp -s help_word.txt help_opt.txt && grep -q "^usage: svbrdf $c" help_word.txt &&
        pass "svbrdf help $c is svbrdf $c --help" || fail "svbrdf help $c: $(head -1 help_word.txt)"
done
"$SVBRDF" help >help_word.txt 2>&1 && "$SVBRDF" --help >help_opt.txt 2>&1 && cmp -s help_word.txt help_opt.txt &&
    pass "svbrdf help alone is svbrdf --help" || fail "svbrdf help alone: $(head -1 help_word.txt)"
refused "help, a misspelt command" "svbrdf help: unknown command 'fitt' (did you mean fit?)" help fitt
refused "help, two commands" "svbrdf help: one command expected, got 'fit' and 'synth'" help fit synth
refused "an option far from every option" "svbrdf fit: unknown option '--xy'" fit x.json --xy
"$SVBRDF" fit --tile zero x.json >/dev/null 2>err.txt
[ $? -eq 2 ] && grep -q "tile: 'zero' is not a number" err.txt && pass "bad --tile" || fail "bad --tile"

if "$SVBRDF" devices >devices.txt 2>&1 && grep -q "^0: " devices.txt &&
    grep -q "type: [a-z]*, compute units: [0-9]*, memory: [0-9]* MiB" devices.txt &&
    grep -q "OpenCL C [0-9]" devices.txt; then
    pass "devices lists index, type, compute units, memory, OpenCL C version"
else
    fail "devices"
    cat devices.txt
fi

# devices --json: the table's devices, in its order, with its fields; the
# idle platforms as an array
"$SVBRDF" devices --json >devices.json 2>err.txt || fail "devices --json: $(head -1 err.txt)"
"$SVBRDF" devices >devices.txt 2>&1
/usr/bin/python3 - devices.json devices.txt <<'PY' && pass "devices --json: the table's devices and fields" || fail "devices --json"
import json, re, sys
j = json.load(open(sys.argv[1]))
table = open(sys.argv[2]).read()
names = re.findall(r"^(\d+): (.*)$", table, re.M)
got = [(str(d["index"]), d["name"]) for d in j["devices"]]
print("table", names, "json", got)
ok = got == names and len(got) > 0
for d in j["devices"]:
    line = "type: %s, compute units: %d, memory: %.0f MiB" % (d["type"], d["compute_units"], d["memory_bytes"] / 1048576.0)
    ok &= line in table and isinstance(d["double"], bool) and d["opencl_c"].startswith("OpenCL C")
idle = re.search(r"^platforms without a device: (.*)$", table, re.M)
ok &= j["idle_platforms"] == (idle.group(1).split(", ") if idle else [])
sys.exit(0 if ok else 1)
PY

# a platform installed without a device is named, with the way to enable
# Mesa's rusticl where that is the one
if RUSTICL_ENABLE=llvmpipe "$SVBRDF" devices 2>/dev/null | grep -q llvmpipe; then
    env -u RUSTICL_ENABLE "$SVBRDF" devices >idle.txt 2>&1
    if grep -q "^platforms without a device: .*rusticl" idle.txt && grep -q "RUSTICL_ENABLE=llvmpipe" idle.txt &&
        ! grep -q "^[0-9]*: llvmpipe" idle.txt; then
        pass "devices names rusticl, disabled, and how to enable it"
    else
        fail "devices: no word of the disabled rusticl"
        cat idle.txt
    fi
    RUSTICL_ENABLE=llvmpipe "$SVBRDF" devices >on.txt 2>&1
    grep -q "^platforms without a device: .*rusticl" on.txt && fail "devices: rusticl enabled, yet named idle" ||
        pass "devices: rusticl enabled is listed, not named idle"
else
    echo "rusticl not installed: its hint not checked"
fi

cat >s.json <<'JSON'
{"scene": "stripes", "width": 40, "height": 29, "noise": {"relative": 0.01, "shot": 0.0001},
 "seed": 9, "rings": [{"theta_i": 40, "n": 12}, {"theta_i": 60, "n": 9, "sense": -1}],
 "output": {"folder": "a"}}
JSON
run_ok "synth, default bands" "$SVBRDF" synth --quiet s.json
run_ok "synth --tile 3 --out b" "$SVBRDF" synth --quiet --tile 3 --out b s.json
same=1
for f in a/capture_*.png; do
    cmp -s "$f" "b/$(basename "$f")" || same=0
done
[ $same -eq 1 ] && pass "synthetic capture (noise included) is identical for 3-row bands" || fail "synth depends on the band size"
[ -f b/truth/maps.json ] && [ -f b/fit.json ] && pass "--out moves the output" || fail "--out"

run_ok "fit, default bands" "$SVBRDF" fit --quiet a/fit.json
run_ok "fit --tile 7 --device 0 --out m7" "$SVBRDF" fit --quiet --tile 7 --device 0 --out m7 a/fit.json
run_ok "fit --device cpu --out mcpu" "$SVBRDF" fit --quiet --device cpu --out mcpu a/fit.json
same=1
for f in a/maps/*.exr a/maps/*.png; do
    cmp -s "$f" "m7/$(basename "$f")" || { same=0; echo "   differs: $f"; }
done
[ $same -eq 1 ] && pass "maps are identical with 7-row bands" || fail "maps depend on the band size"
cmp -s a/maps/phi_a.exr mcpu/phi_a.exr && pass "--device cpu picks the same device" || fail "--device cpu"

"$SVBRDF" fit a/fit.json --out progress >out.txt 2>err.txt
grep -q "^maps written to .*/progress (manifest" out.txt && pass "fit says where the maps went" || fail "fit output line"
grep -q "fit: .* pixels in .* s (.* px/s)" err.txt && grep -q "median relative residual" err.txt &&
    pass "fit prints a summary" || fail "fit summary"
ls progress | grep -q partial && fail "partial files left" || pass "no partial files after a run"
# into a log (stderr not a terminal): no progress line in a run shorter
# than the default 30 s; with a tiny --progress S a whole line (no carriage
# return) after every band but the last, which the summary reports;
# --progress 0 and --quiet: none; a negative S is refused
grep -q "^fit: band " err.txt && fail "progress lines in a short run's log" || pass "no progress line in a short run's log"
"$SVBRDF" fit a/fit.json --out progress2 --tile 3 --progress 0.000001 >out.txt 2>err.txt
n=$(grep -c "^fit: band [0-9]*/10, [0-9]*/1160 pixels ([0-9]*%), [0-9]* px/s, [0-9]* s left\$" err.txt)
[ "$n" -eq 9 ] && ! grep -q "$(printf '\r')" err.txt && pass "--progress: a whole line after each of bands 1-9 of 10 in the log" ||
    fail "--progress: $n lines: $(grep band err.txt | head -3)"
"$SVBRDF" fit a/fit.json --out progress3 --tile 3 --progress 0 >out.txt 2>err.txt
grep -q "^fit: band " err.txt && fail "--progress 0 wrote progress" || pass "--progress 0: none"
"$SVBRDF" fit a/fit.json --out progress4 --tile 3 --progress 0.000001 --quiet >out.txt 2>err.txt
[ ! -s err.txt ] && pass "--quiet: no progress" || fail "--quiet wrote: $(head -2 err.txt)"
"$SVBRDF" synth s.json --out progress6 --tile 3 --progress 0.000001 >out.txt 2>err.txt
n=$(grep -c "^synth: band [0-9]*/10, [0-9]*/1160 pixels ([0-9]*%), [0-9]* px/s, [0-9]* s left\$" err.txt)
[ "$n" -eq 9 ] && pass "synth --progress: a whole line after each of bands 1-9 of 10" ||
    fail "synth --progress: $n lines: $(grep band err.txt | head -3)"
expect_error "--progress -1" progress5 "svbrdf fit: --progress: '-1' is not a number of seconds in [0, 1e6]" \
    "$SVBRDF" fit a/fit.json --out progress5 --progress -1

# --dry-run: the run is checked and planned (the plan line names the bands
# that --tile asks for), and nothing is made: not the output folder nor
# any parent of it, not the report, not the alignment's warps.json
run_ok "fit --dry-run" "$SVBRDF" fit a/fit.json --dry-run --tile 7 --out dry/run/maps
grep -q "fit: dry run: .* the 21 inputs' headers, .* 5 bands of 7 rows .* would be fitted into dry/run/maps. Nothing fitted, nothing written" err.txt &&
    pass "fit --dry-run prints the plan: 5 bands of 7 rows" || fail "fit --dry-run plan: $(tail -1 err.txt)"
# the capture line says how the inputs are read: channels, depth, transfer
grep -q "^fit: 40x29 pixels, 21 images (RGB 16-bit linear) in 2 rings, ggx" err.txt &&
    pass "the capture line: RGB 16-bit linear" || fail "the capture line: $(head -1 err.txt)"
sed 's|"transfer":[[:space:]]*"linear"|"transfer": "srgb"|' a/fit.json >a/fit_srgb.json
run_ok "fit --dry-run, transfer srgb" "$SVBRDF" fit a/fit_srgb.json --dry-run --out dry3
grep -q "^fit: 40x29 pixels, 21 images (RGB 16-bit srgb) in 2 rings" err.txt &&
    pass "the capture line: RGB 16-bit srgb" || fail "the capture line (srgb): $(head -1 err.txt)"
[ ! -e dry ] && [ ! -s out.txt ] && pass "fit --dry-run made no folder and wrote no map" ||
    fail "fit --dry-run made something: $(find dry 2>/dev/null | head -3) $(head -1 out.txt)"
sed 's|"output":[[:space:]]*{|"align": {"reference": 0}, "output": {"report": true, |' a/fit.json >a/fit_align.json
grep -q '"align": {"reference": 0}' a/fit_align.json || fail "fit_align.json not made"
run_ok "fit --dry-run, with alignment and a report" "$SVBRDF" fit a/fit_align.json --dry-run --out dry2
grep -q "dry run: the images would be registered first" err.txt && [ ! -e dry2 ] &&
    pass "fit --dry-run says it would align, and does not" || fail "fit --dry-run with alignment: $(ls dry2 2>&1)"
# what a run would stop on, the dry run stops on: an output folder below a file, a missing input
: >afile
expect_error "fit --dry-run, output below a file" none "cannot create output folder 'afile/x': 'afile' is not a folder" \
    "$SVBRDF" fit a/fit.json --dry-run --out afile/x
# synth --dry-run: the plan (the images it would write and their size) and
# nothing made; an output folder below a file is refused as by the run
run_ok "synth --dry-run" "$SVBRDF" synth s.json --dry-run --out sdry/run
grep -q "^synth: dry run: .* 21 images of 40x29 (PNG), at most 0.1 MiB before compression, ground truth in sdry/run/truth and fit.json would be written into sdry/run. Nothing rendered, nothing written" err.txt &&
    pass "synth --dry-run prints the plan: 21 images of 40x29" || fail "synth --dry-run plan: $(tail -1 err.txt)"
[ ! -e sdry ] && [ ! -s out.txt ] && pass "synth --dry-run made no folder and wrote nothing" ||
    fail "synth --dry-run made something: $(find sdry 2>/dev/null | head -3)"
expect_error "synth --dry-run, output below a file" none "cannot create output folder 'afile/x': 'afile' is not a folder" \
    "$SVBRDF" synth s.json --dry-run --out afile/x
# One run at a time writes an output folder: a folder another run holds
# (its lock taken here with flock(1), as a running fit holds it) is refused
# naming that run, by fit, its dry run and synth; a lock file left by a
# run that was killed (no one holds it) stops nothing, and a finished run
# removes it
mkdir -p held
echo "svbrdf fit, pid 99999" >held/.svbrdf-lock
if command -v flock >/dev/null 2>&1; then
    # -o: the lock is flock's own, not its child's, so that killing it frees the folder
    flock -n -o held/.svbrdf-lock sleep 60 >/dev/null 2>&1 &
    holder=$!
    sleep 0.3
    held_msg="output folder 'held' is being written by another run (svbrdf fit, pid 99999): wait for it to end, or give this one another folder (--out)"
    expect_error "fit into a folder another run holds" none "svbrdf fit: $held_msg" "$SVBRDF" fit a/fit.json --out held
    expect_error "fit --dry-run, the same" none "svbrdf fit: $held_msg" "$SVBRDF" fit a/fit.json --dry-run --out held
    expect_error "synth, the same" none "svbrdf synth: $held_msg" "$SVBRDF" synth s.json --out held
    [ -z "$(ls held)" ] && pass "the runs refused wrote nothing into the folder" || fail "refused runs wrote: $(ls held)"
    kill $(pgrep -P $holder 2>/dev/null) $holder 2>/dev/null
    wait $holder 2>/dev/null
else
    echo "flock(1) not installed: a held folder not checked"
fi
run_ok "fit beside a lock file no run holds" "$SVBRDF" fit --quiet a/fit.json --out held
[ -f held/maps.json ] && [ ! -e held/.svbrdf-lock ] && pass "a stale lock stopped nothing; the finished run removed it" ||
    fail "after the stale lock: $(ls -A held | head -3)"
# and the run itself says the same, for the folder below a file and for a
# file in the folder's place
expect_error "fit, output below a file" none "cannot create output folder 'afile/x': 'afile' is not a folder" \
    "$SVBRDF" fit a/fit.json --out afile/x
expect_error "fit, output a file" none "cannot create output folder 'afile': 'afile' is not a folder" \
    "$SVBRDF" fit a/fit.json --out afile
sed 's|capture_%02d.png|nothere_%02d.png|' a/fit.json >a/fit_missing.json
expect_error "fit --dry-run, a missing input" none "nothere_00.png" "$SVBRDF" fit a/fit_missing.json --dry-run
finish
