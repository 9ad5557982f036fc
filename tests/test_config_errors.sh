#!/bin/sh
# Bad run configurations and bad captures stop `svbrdf fit` / `svbrdf synth`
# before any work: a non-zero exit, a message naming the JSON path or the
# file, and no output file left behind.
. "$SRCDIR/tests/lib.sh"

mk_capture() { # NAME WIDTH HEIGHT CHANNELS BITS
    cat >"$1.json" <<JSON
{"scene": "uniform", "width": $2, "height": $3, "channels": $4, "bit_depth": $5,
 "rings": [{"theta_i": 45, "n": 20}], "output": {"folder": "$1", "formats": ["exr"]}}
JSON
    "$SVBRDF" synth --quiet "$1.json" || fail "synth $1"
}
mk_capture cap 48 32 3 16
mk_capture big 64 32 3 16
mk_capture b8 48 32 3 8
mk_capture gray 48 32 1 16

# A fit config over cap/ with the images listed one by one, image 3 replaced.
good_rings='[{"theta_i": 45, "n": 20}]'
fit_config() { # FILE INPUTS_JSON [EXTRA_KEYS]
    cat >"$1" <<JSON
{"inputs": $2, "rings": $good_rings, "output": {"folder": "out"}${3:-}}
JSON
}

fit_config ok.json "[$(inputs_with cap/capture_03.png)]"
run_ok "the good config fits" "$SVBRDF" fit --quiet ok.json
rm -rf out

fit_config unknown.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "distrbution": "ggx"'
expect_error "unknown key" out 'distrbution: unknown key: did you mean "distribution"? (expected one of: inputs,' \
    "$SVBRDF" fit unknown.json
# a key far from every key is not guessed at; one inside an object is
# guessed from that object's keys (a transposition is one edit)
# a configuration not found names the file beside it that its name likely
# misspells; none where nothing is near
expect_error "a misspelt configuration" out "unknwon.json: cannot open: No such file or directory (did you mean 'unknown.json'?)" \
    "$SVBRDF" fit unknwon.json
expect_error "a configuration not found" out "elsewhere.json: cannot open: No such file or directory" \
    "$SVBRDF" fit elsewhere.json
grep -q "did you mean" err.txt && fail "elsewhere.json: a guess at what it misspells" || pass "elsewhere.json: no guess"
fit_config far.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "colour": "red"'
expect_error "unknown key, no near one" out "colour: unknown key (expected one of: inputs," "$SVBRDF" fit far.json
fit_config swapped.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "fit": {"laens": 4}'
expect_error "unknown key in an object" out 'fit.laens: unknown key: did you mean "lanes"' "$SVBRDF" fit swapped.json

fit_config type.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "distribution": 3'
expect_error "wrong type" out "distribution: expected a string, got a number" "$SVBRDF" fit type.json

fit_config enum.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "distribution": "phong"'
expect_error "unknown distribution" out "distribution: 'phong' is not one of: ggx, beckmann, exppow" "$SVBRDF" fit enum.json
grep -q "did you mean" err.txt && fail "phong: a guess at what it misspells" || pass "phong: no guess"
fit_config enum2.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "distribution": "bekmann"'
expect_error "a misspelt distribution" out \
    "distribution: 'bekmann' is not one of: ggx, beckmann, exppow (did you mean \"beckmann\"?)" "$SVBRDF" fit enum2.json

fit_config staged.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "fit": {"staged_tolerance": 0.5}'
expect_error "staged tolerance out of range" out "fit.staged_tolerance: 0.5 is out of range [1e-12, 0.1]" \
    "$SVBRDF" fit staged.json
fit_config ksmax.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "fit": {"ks_max": 0.5}'
expect_error "ks_max out of range" out "fit.ks_max: 0.5 is out of range [1, 1e+17]" "$SVBRDF" fit ksmax.json
fit_config rule.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "fit": {"one_ring_rule": {"recentre": "rouhger"}}'
expect_error "a misspelt recentre of the one-ring rule" out \
    "fit.one_ring_rule.recentre: 'rouhger' is not one of: never, rougher, both (did you mean \"rougher\"?)" \
    "$SVBRDF" fit rule.json
fit_config prec.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "fit": {"precision": "half"}'
expect_error "unknown precision" out "fit.precision: 'half' is not one of: single, double" "$SVBRDF" fit prec.json

good_rings='[{"theta_i": 95, "n": 20}]'
fit_config range.json '{"pattern": "cap/capture_%02d.png", "count": 20}'
expect_error "out of range" out "rings[0].theta_i: 95 is out of range [1, 85]" "$SVBRDF" fit range.json

good_rings='[{"theta_i": 45, "n": 20, "sense": "cw"}]'
fit_config sense.json '{"pattern": "cap/capture_%02d.png", "count": 20}'
expect_error "wrong type in a ring" out "rings[0].sense: expected an integer, got a string" "$SVBRDF" fit sense.json

good_rings='[{"theta_i": 45, "n": 16}, {"theta_i": 60, "n": 4}]'
fit_config few.json '{"pattern": "cap/capture_%02d.png", "count": 20}'
expect_error "ring of fewer than 5 images" out "rings[1].n: a ring of 4 images is too few: at least 5 are needed" "$SVBRDF" fit few.json

good_rings='[{"theta_i": 45, "n": 257}]'
fit_config many.json '{"pattern": "cap/capture_%02d.png", "count": 20}'
expect_error "ring of more than 256 images" out "rings[0].n: 257 is out of range [1, 256]" "$SVBRDF" fit many.json

# a ring of 5 is enough beside another (docs/fit.md, "What a capture needs")
good_rings='[{"theta_i": 45, "n": 15}, {"theta_i": 60, "n": 5}]'
fit_config five.json '{"pattern": "cap/capture_%02d.png", "count": 20}'
run_ok "a ring of 5 images beside one of 15 fits" "$SVBRDF" fit --quiet five.json
grep -q "warning" err.txt && fail "two rings warned: $(cat err.txt)" || pass "two rings: no warning"
rm -rf out

# one ring of 7 runs, with a warning
good_rings='[{"theta_i": 45, "n": 7}]'
fit_config seven.json '{"pattern": "cap/capture_%02d.png", "count": 7}'
run_ok "one ring of 7 images fits" "$SVBRDF" fit --quiet seven.json
grep -qF "seven.json: one ring of 7 images: phi_a and the normal are measured less well than with 8" err.txt &&
    pass "one ring of 7: warned" || fail "one ring of 7: no warning: $(cat err.txt)"
rm -rf out

# fewer values a pixel than unknowns: 6 gray images against exppow's 8
good_rings='[{"theta_i": 45, "n": 6}]'
fit_config under.json '{"pattern": "gray/capture_%02d.png", "count": 6}' ', "distribution": "exppow"'
expect_error "fewer values than unknowns" out \
    "under.json: 6 gray images give 6 values a pixel, fewer than the 8 unknowns of the exppow model" \
    "$SVBRDF" fit under.json

good_rings='[{"theta_i": 45, "n": 16}]'
fit_config count.json '{"pattern": "cap/capture_%02d.png", "count": 20}'
expect_error "inputs and rings disagree" out "inputs: 20 images, but the rings hold 16" "$SVBRDF" fit count.json
# one image: the count's noun in the singular
fit_config one.json '["cap/capture_00.png"]'
expect_error "one input for a ring of 16" out "inputs: 1 image, but the rings hold 16" "$SVBRDF" fit one.json
good_rings='[{"theta_i": 45, "n": 20}]'

fit_config missing.json "[$(inputs_with cap/nothing_here.png)]"
expect_error "missing file" out "inputs[3]: cannot open '" "$SVBRDF" fit missing.json
grep -q "did you mean" err.txt && fail "nothing_here.png: a guess" || pass "nothing_here.png: no guess"
# a typo in a pattern's folder or file name names the file likely meant;
# another photograph of the series (digits apart) is no guess: a shot not
# taken is not a typo
fit_config folder.json '{"pattern": "cpa/capture_%02d.png", "count": 20}'
expect_error "a misspelt folder" out "inputs[0]: cannot open 'cpa/capture_00.png': No such file or directory (did you mean 'cap/capture_00.png'?)" \
    "$SVBRDF" fit folder.json
fit_config name.json '{"pattern": "cap/captrue_%02d.png", "count": 20}'
expect_error "a misspelt file name" out "(did you mean 'cap/capture_00.png'?)" "$SVBRDF" fit name.json
mkdir -p series
cp cap/capture_00.png series/shot_1.png
fit_config series.json "[$(inputs_with series/shot_2.png)]"
expect_error "a shot of the series missing" out "inputs[3]: cannot open 'series/shot_2.png': No such file or directory" \
    "$SVBRDF" fit series.json
grep -q "did you mean" err.txt && fail "shot_2.png: a guess ($(head -1 err.txt))" || pass "shot_2.png: no guess at shot_1.png"

fit_config size.json "[$(inputs_with big/capture_03.png)]"
expect_error "image of another size" out "inputs[3]: 64x32, expected 48x32" "$SVBRDF" fit size.json

fit_config depth.json "[$(inputs_with b8/capture_03.png)]"
expect_error "image of another bit depth" out "inputs[3]: 8-bit, expected 16-bit" "$SVBRDF" fit depth.json

fit_config chans.json "[$(inputs_with gray/capture_03.png)]"
expect_error "gray among RGB" out "inputs[3]: gray, expected RGB" "$SVBRDF" fit chans.json

fit_config notimg.json "[$(inputs_with ok.json)]"
expect_error "a file that is not an image" out "inputs[3]: '" "$SVBRDF" fit notimg.json

fit_config pattern.json '{"pattern": "cap/capture_%s.png", "count": 20}'
expect_error "bad pattern" out "inputs.pattern: 'cap/capture_%s.png' must hold one integer conversion" "$SVBRDF" fit pattern.json

fit_config roi.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "roi": {"x": 40, "y": 0, "width": 16, "height": 8}'
expect_error "roi outside the images" out "roi: x 40, y 0, 16x8 lies outside the 48x32 images" "$SVBRDF" fit roi.json

fit_config sat.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "black_level": 300, "saturation_level": 200'
expect_error "saturation below black" out "saturation_level: 200 must be above black_level 300" "$SVBRDF" fit sat.json

printf '{"inputs": [\n  "a.png",\n  oops ]}\n' >bad.json
expect_error "not JSON" out "bad.json:3:3: not valid JSON" "$SVBRDF" fit bad.json

fit_config dup.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "transfer": "srgb", "transfer": "linear"'
expect_error "duplicate key" out "transfer: duplicate key" "$SVBRDF" fit dup.json

fit_config dev.json '{"pattern": "cap/capture_%02d.png", "count": 20}' ', "device": "no-such-device"'
expect_error "no such device" out "no OpenCL device or platform name contains 'no-such-device'" "$SVBRDF" fit dev.json
expect_error "no such device index" out "device 99 does not exist" "$SVBRDF" fit --device 99 ok.json

echo "not a folder" >afile
expect_error "unwritable output folder" afile/maps "cannot create output folder 'afile/maps'" "$SVBRDF" fit --out afile/maps ok.json

expect_error "missing config" out "cannot open" "$SVBRDF" fit nothing.json

cat >synth_bad.json <<'JSON'
{"scene": "spiral", "rings": [{"theta_i": 45, "n": 20}], "output": {"folder": "sout"}}
JSON
expect_error "synth: unknown scene" sout "scene: 'spiral' is not one of: uniform, stripes, disc, tilted, population" "$SVBRDF" synth synth_bad.json
cat >synth_noise.json <<'JSON'
{"scene": "disc", "noise": {"relative": -0.1}, "rings": [{"theta_i": 45, "n": 20}], "output": {"folder": "sout"}}
JSON
expect_error "synth: out-of-range noise" sout "noise.relative: -0.1 is out of range [0, 1]" "$SVBRDF" synth synth_noise.json
cat >synth_rings.json <<'JSON'
{"scene": "disc", "output": {"folder": "sout"}}
JSON
expect_error "synth: no rings" sout "rings: missing" "$SVBRDF" synth synth_rings.json
# each command given the other's configuration names the one to run
# (before the first key it does not know)
expect_error "fit given synth's configuration" sout \
    'synth_noise.json: a configuration of svbrdf synth (it has "scene" and no "inputs"): `svbrdf synth` renders its capture' \
    "$SVBRDF" fit synth_noise.json
expect_error "synth given fit's configuration" out \
    'ok.json: a configuration of svbrdf fit (it has "inputs"): `svbrdf fit` fits it' "$SVBRDF" synth ok.json
cat >synth_prec.json <<'JSON'
{"scene": "disc", "precision": 64, "rings": [{"theta_i": 45, "n": 20}], "output": {"folder": "sout"}}
JSON
expect_error "synth: precision not a name" sout "precision: expected a string, got a number" "$SVBRDF" synth synth_prec.json
finish
