#!/bin/sh
# `--set PATH=VALUE` (docs/config.md, "Overriding keys"): a fit with keys
# set on the command line gives, byte for byte, the maps of the same
# configuration written with those keys in the file (so the values reach
# the run as JSON, strings where they are not JSON, an object made where
# the path needs one, an array item replaced by its index), and maps.json
# records them in order under "overrides"; synth, render --capture,
# report --capture and compare (both devices' fits) take them too. A value
# set is checked as one written (an out-of-range loop count is refused
# with the configuration's own message); a path that does not fit the
# configuration is refused naming the setting; nothing is written then.
# A run is resumed only with the same settings (they are part of its key).
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "stripes", "width": 24, "height": 16, "noise": {"relative": 0.01},
 "rings": [{"theta_i": 30, "n": 6}, {"theta_i": 60, "n": 6, "phi0": 30}], "output": {"folder": "c"}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
# c/fit.json without its "fit" object, and the same with the keys written in
python3 - <<'PY' || fail "write the configurations"
import json
cfg = json.load(open("c/fit.json"))
fit = cfg.pop("fit")
json.dump(cfg, open("c/bare.json", "w"), indent=1)
cfg["fit"] = dict(fit, loops=1)
cfg["distribution"] = "beckmann"
cfg["rings"][1]["phi0"] = 31
cfg["output"] = {"folder": "maps_file", "formats": ["exr"]}
json.dump(cfg, open("c/written.json", "w"), indent=1)
PY
rr=$(python3 -c 'import json; print(json.load(open("c/fit.json"))["fit"]["retry_residual"])')
run_ok "fit with the keys written in the file" "$SVBRDF" fit --quiet c/written.json
run_ok "fit with the keys set on the command line" "$SVBRDF" fit --quiet c/bare.json \
    --set fit.retry_residual="$rr" --set fit.loops=1 --set distribution=beckmann \
    --set 'rings[1].phi0=31' --set output.folder=maps_set --set 'output.formats=["exr"]'
same_maps c/maps_file c/maps_set "--set fit.*, distribution, rings[1].phi0, output.* against the same keys in the file"
python3 - c/maps_set/maps.json "$rr" <<'PY' && pass "maps.json lists the settings in order under overrides" ||
import json, sys
ov = json.load(open(sys.argv[1])).get("overrides")
want = ["fit.retry_residual=" + sys.argv[2], "fit.loops=1", "distribution=beckmann", "rings[1].phi0=31",
        "output.folder=maps_set", 'output.formats=["exr"]']
sys.exit(0 if ov == want else f"overrides: {ov}")
PY
    fail "maps.json overrides"
python3 -c 'import json, sys; sys.exit("overrides" in json.load(open("c/maps_file/maps.json")))' &&
    pass "no overrides key without --set" || fail "maps.json has overrides without --set"

# the plan says what the configuration was read with, before any work
"$SVBRDF" fit --dry-run c/bare.json --set fit.loops=1 --set distribution=beckmann >/dev/null 2>dry.txt ||
    fail "dry run with --set: $(cat dry.txt)"
grep -qxF "fit: c/bare.json read with 2 --set: fit.loops=1, distribution=beckmann" dry.txt &&
    pass "the dry run names the settings" || fail "the dry run's settings line: $(cat dry.txt)"

# render --capture reads the configuration with the same --set: the maps
# fitted with them re-render their capture as the file's maps do theirs
# (without them, ring 1's azimuths and the distribution are the file's: not)
run_ok "render the written keys' maps" "$SVBRDF" render --quiet c/maps_file --capture c/written.json --out r_file
run_ok "render the --set maps with the same --set" "$SVBRDF" render --quiet c/maps_set --capture c/bare.json \
    --set fit.loops=1 --set distribution=beckmann --set 'rings[1].phi0=31' --out r_set
run_ok "render the --set maps without them" "$SVBRDF" render --quiet c/maps_set --capture c/bare.json --out r_none
cmp -s r_file/render_error.exr r_set/render_error.exr && ! cmp -s r_file/render_error.exr r_none/render_error.exr &&
    pass "render --capture with --set: the error map of the written keys" || fail "render --capture with --set"

# report --capture: the samples it embeds are those of the capture read with
# the settings (ring 1's azimuths moved by rings[1].phi0), not the file's
run_ok "report with the written keys" "$SVBRDF" report --quiet c/maps_set --capture c/written.json \
    --pixel 3,5 --pixel 20,11 --out rep_file
run_ok "report with the same --set" "$SVBRDF" report --quiet c/maps_set --capture c/bare.json \
    --set distribution=beckmann --set 'rings[1].phi0=31' --pixel 3,5 --pixel 20,11 --out rep_set
run_ok "report without them" "$SVBRDF" report --quiet c/maps_set --capture c/bare.json \
    --pixel 3,5 --pixel 20,11 --out rep_none
python3 - rep_file/report.html rep_set/report.html rep_none/report.html <<'PY' >rep.txt &&
import json, sys
def pixels(path):
    html = open(path).read()
    data, _ = json.JSONDecoder().raw_decode(html[html.index('const DATA = ') + 13:].replace('<\\/', '</'))
    return [[ring['samples'] for ring in p['rings']] for p in data['pixels']]
f, s, n = (pixels(p) for p in sys.argv[1:])
az = lambda px: [q['phi_deg'] for q in px[0][1]]
print(f'ring 1 azimuths of pixel (3, 5): written {az(f)[0]:.4g}, --set {az(s)[0]:.4g}, without {az(n)[0]:.4g}')
sys.exit(0 if f == s and f != n and len(f) == 2 else 1)
PY
    pass "report --capture with --set embeds the written keys' samples: $(cat rep.txt)" ||
    fail "report --capture with --set: $(cat rep.txt)"

# compare: both devices' fits read the configuration with the settings, so
# each is the fit --set made, and its maps.json lists them
run_ok "compare with --set" "$SVBRDF" compare --quiet c/bare.json --devices 0,0 --max-outside 0 --out cmp_set \
    --set fit.retry_residual="$rr" --set fit.loops=1 --set distribution=beckmann \
    --set 'rings[1].phi0=31' --set 'output.formats=["exr"]'
same_maps c/maps_set cmp_set/a "compare --set, device A, against fit --set"
same_maps c/maps_set cmp_set/b "compare --set, device B, against fit --set"
python3 -c 'import json, sys; sys.exit(json.load(open("cmp_set/b/maps.json")).get("overrides", [])[2:4]
            != ["distribution=beckmann", "rings[1].phi0=31"])' &&
    pass "compare's maps.json lists the settings" || fail "compare's maps.json overrides"

# synth: the seed set gives the capture of a configuration with that seed
sed 's/"scene"/"seed": 7, "scene"/; s/"folder": "c"/"folder": "c7"/' s.json >s7.json
run_ok "synth, seed 7 in the file" "$SVBRDF" synth --quiet s7.json
run_ok "synth, --set seed=7" "$SVBRDF" synth --quiet s.json --set seed=7 --set output.folder=c7set
cmp -s c7/capture_05.png c7set/capture_05.png && ! cmp -s c/capture_05.png c7set/capture_05.png &&
    pass "synth --set seed=7: the images of seed 7" || fail "synth --set seed=7"

# refusals, before any output
expect_error "a value out of range" maps_bad "fit.loops: 99 is out of range" \
    "$SVBRDF" fit --quiet c/bare.json --set fit.loops=99 --set output.folder=maps_bad
expect_error "an index past the array" maps_bad "--set 'rings[3].theta_i=45': rings holds 2 items" \
    "$SVBRDF" fit --quiet c/bare.json --set 'rings[3].theta_i=45' --set output.folder=maps_bad
expect_error "a key the configuration does not have" maps_bad "loop" \
    "$SVBRDF" fit --quiet c/bare.json --set fit.loop=2 --set output.folder=maps_bad
expect_error "no '='" maps_bad "--set 'fit.loops': written PATH=VALUE" \
    "$SVBRDF" fit --quiet c/bare.json --set fit.loops --set output.folder=maps_bad
expect_error "a path through a number" maps_bad "--set 'black_level.x=1': black_level is not an object" \
    "$SVBRDF" fit --quiet c/bare.json --set black_level.x=1 --set output.folder=maps_bad

# resume: only with the same settings
cat >big.json <<'JSON'
{"scene": "disc", "width": 48, "height": 96, "noise": {"relative": 0.01},
 "rings": [{"theta_i": 45, "n": 20}], "output": {"folder": "cb"}}
JSON
run_ok "synth a larger capture" "$SVBRDF" synth --quiet big.json
killed_after_bands cut 2 "$SVBRDF" fit --quiet --tile 4 --out cut cb/fit.json --set fit.loops=1
"$SVBRDF" fit --quiet --tile 4 --out cut --resume cb/fit.json --set fit.loops=2 >/dev/null 2>err.txt
[ $? -ne 0 ] && grep -q "had another configuration" err.txt &&
    pass "resume with another --set is refused" || fail "resume with another --set: $(cat err.txt)"
run_ok "resume with the same --set" "$SVBRDF" fit --quiet --tile 4 --out cut --resume cb/fit.json --set fit.loops=1
run_ok "the same, uninterrupted" "$SVBRDF" fit --quiet --tile 4 --out whole cb/fit.json --set fit.loops=1
same_maps whole cut "resumed with the same --set against the uninterrupted run"
finish
