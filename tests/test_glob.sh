#!/bin/sh
# Inputs named by a shell-style pattern, {"glob": PATTERN} (docs/config.md):
# every file it matches, in name order with runs of digits compared as
# numbers. A capture renamed shot-1.png .. shot-12.png (as a camera or a
# script without zero padding names them) fits through "shot-*.png" to
# maps byte-identical to those of the original list; in byte order
# shot-10.png would come before shot-2.png and the lights would be
# misassigned. Refused, naming the pattern: no match, more files than the
# rings hold (naming the first and the last), "count" beside "glob".
. "$SRCDIR/tests/lib.sh"

cat >cap.json <<'JSON'
{"scene": "stripes", "width": 24, "height": 16, "channels": 3, "noise": {"relative": 0.01},
 "rings": [{"theta_i": 45, "n": 12}], "output": {"folder": "cap"}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet cap.json
run_ok "fit (the pattern synth wrote)" "$SVBRDF" fit --quiet cap/fit.json
mkdir -p cap/shots
i=0
while [ $i -lt 12 ]; do
    cp "$(printf 'cap/capture_%02d.png' $i)" "cap/shots/shot-$((i + 1)).png"
    i=$((i + 1))
done
mkdir -p cap/shots/shot-99.png.d   # a folder the pattern also matches: no photograph

# fit_glob NAME INPUTS: cap/fit_NAME.json, synth's fit.json with "inputs"
# replaced by INPUTS (JSON), maps in cap/maps_NAME
fit_glob() {
    python3 - cap/fit.json "cap/fit_$1.json" "$2" "$1" <<'PY' || fail "write cap/fit_$1.json"
import json, sys
cfg = json.load(open(sys.argv[1]))
cfg["inputs"] = json.loads(sys.argv[3])
cfg["output"]["folder"] = "maps_" + sys.argv[4]
json.dump(cfg, open(sys.argv[2], "w"), indent=1)
PY
}

fit_glob glob '{"glob": "shots/shot-*"}'
run_ok "fit shot-1.png .. shot-12.png through a glob" "$SVBRDF" fit --quiet cap/fit_glob.json
same_maps cap/maps cap/maps_glob "a glob over unpadded numbers, in numeric order"

fit_glob none '{"glob": "shots/*.tif"}'
expect_error "a glob matching nothing" cap/maps_none "inputs.glob: 'cap/shots/*.tif' matches no file" \
    "$SVBRDF" fit --quiet cap/fit_none.json
cp cap/capture_00.png cap/shots/shot-13.png
fit_glob more '{"glob": "shots/shot-*.png"}'
expect_error "a glob matching 13 files for 12 images" cap/maps_more \
    "inputs.glob: 'cap/shots/shot-*.png' matches 13 files (from 'cap/shots/shot-1.png' to 'cap/shots/shot-13.png' in name order), but the rings hold 12" \
    "$SVBRDF" fit --quiet cap/fit_more.json
fit_glob count '{"glob": "shots/shot-*.png", "count": 12}'
expect_error "a glob with a count" cap/maps_count 'a "glob" takes no "count" or "first"' \
    "$SVBRDF" fit --quiet cap/fit_count.json
finish
