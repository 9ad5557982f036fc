#!/bin/sh
# svbrdf export --gltf (issue 6): the exported asset passes the Khronos glTF
# validator (npm package gltf-validator) with no error, and its material,
# decoded by the glTF specification's formulas (tests/gltf_check.c), gives
# back alpha_x and alpha_y within 1%, phi_a within 0.5 degrees, the normal
# within 0.1 degrees and kd, ks within 1%, for ground-truth maps and for
# fitted ones; a failed export leaves no file.
. "$SRCDIR/tests/lib.sh"

NODE_PATH=$(npm root -g 2>/dev/null) && export NODE_PATH
if ! command -v node >/dev/null || ! node -e 'require("gltf-validator")' 2>/dev/null; then
    echo "SKIP: node or the npm package gltf-validator is missing (scripts/install-deps.sh installs them)"
    exit 77
fi

cat >s.json <<JSON
{"scene": "population", "width": 40, "height": 32, "seed": 8, "rings": [{"theta_i": 45, "n": 12}],
 "population": {"tilt_max": 15}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
run_ok "fit" "$SVBRDF" fit --quiet c/fit.json
for maps in c/truth c/maps; do
    out=$(echo "$maps" | tr / _)
    mkdir -p "$out"
    run_ok "export $maps" "$SVBRDF" export "$maps" --gltf "$out/sample.gltf"
    cat err.txt
    if node "$SRCDIR/tests/gltf_validate.js" "$out/sample.gltf" >val.txt 2>&1; then
        pass "$maps: the validator reports no error: $(head -1 val.txt)"
    else
        fail "$maps: the validator reports errors"
        sed 's/^/   | /' val.txt | head -20
    fi
    grep -q "KHR_materials_anisotropy" val.txt && pass "$maps: the anisotropy extension is used" ||
        fail "$maps: KHR_materials_anisotropy not among the extensions used"
    if "$TOOLS/gltf_check" "$out/sample.gltf" "$maps" >chk.txt; then
        pass "$maps: $(head -1 chk.txt)"
    else
        fail "$maps: decoded values"
        sed 's/^/   | /' chk.txt
    fi
done
run_ok "export with a fixed scale and size" "$SVBRDF" export c/truth --gltf fixed.gltf --scale 0.05 --size 0.2
grep -q '"radiance_scale":	0.05' fixed.gltf && pass "--scale is recorded" || fail "--scale not in the asset"
"$TOOLS/gltf_check" fixed.gltf c/truth >chk.txt && pass "fixed scale: $(head -1 chk.txt)" || { fail "fixed scale"; cat chk.txt; }
# a name with a space, a '#' (a browser's fragment) and UTF-8: the asset
# names its files as URI references, percent-encoded, and they resolve
mkdir -p names
run_ok "export under a name with a space, a '#' and UTF-8" "$SVBRDF" export c/truth --gltf "names/my sample#1 ä.gltf"
grep -q '"uri":	"my%20sample%231%20%C3%A4.bin"' "names/my sample#1 ä.gltf" &&
    grep -q '"uri":	"my%20sample%231%20%C3%A4_basecolor.png"' "names/my sample#1 ä.gltf" &&
    [ -f "names/my sample#1 ä.bin" ] && [ -f "names/my sample#1 ä_basecolor.png" ] &&
    pass "the files' URIs are percent-encoded (my%20sample%231%20%C3%A4.bin)" || fail "URIs: $(grep -o '"uri":[^,]*' "names/my sample#1 ä.gltf" | head -2)"
node "$SRCDIR/tests/gltf_validate.js" "names/my sample#1 ä.gltf" >val.txt 2>&1 &&
    pass "the validator finds the encoded files: $(head -1 val.txt)" || { fail "the validator on encoded URIs"; head -5 val.txt; }
"$TOOLS/gltf_check" "names/my sample#1 ä.gltf" c/truth >chk.txt && pass "decoded through the encoded URIs: $(head -1 chk.txt)" ||
    { fail "gltf_check through encoded URIs"; head -3 chk.txt; }

mkdir -p bad
expect_error "a name without .gltf" bad "the file name must end in .gltf" "$SVBRDF" export c/truth --gltf bad/x.glb
expect_error "maps that are not there" bad "maps: cannot open" "$SVBRDF" export nowhere --gltf bad/x.gltf
expect_error "a file given for the maps folder" bad \
    "maps: 'c/truth/alpha_x.exr' is a file: give the folder of maps a fit wrote" "$SVBRDF" export c/truth/alpha_x.exr --gltf bad/x.gltf
expect_error "a maps folder misspelt" bad "maps: cannot open 'c/trtuh/maps.json': No such file or directory (did you mean 'c/truth/maps.json'?)" \
    "$SVBRDF" export c/trtuh --gltf bad/x.gltf
expect_error "an unwritable place" bad "cannot create" "$SVBRDF" export c/truth --gltf bad/no/such/x.gltf
finish
