#!/bin/sh
# The exported glTF in an independent renderer (issue 6): three.js (npm
# `three`, GLTFLoader and MeshPhysicalMaterial with KHR_materials_anisotropy,
# _specular and _ior) renders the asset of ground-truth maps with flat
# normals in headless Chromium, and matches `svbrdf render --srgb` at
# >= 38 dB PSNR under three lights (measured 43-45 dB: the browser reads the
# 16-bit textures as 8-bit); against the render at the mirrored light azimuth
# it falls far below, so a wrong direction convention would show.  With
# tilted normals glTF's anisotropic tangent (in the mesh's tangent plane,
# not the shading normal's) differs from the model's: that figure is printed,
# not asserted (docs/export.md).
. "$SRCDIR/tests/lib.sh"

NODE_PATH=$(npm root -g 2>/dev/null) && export NODE_PATH
if ! command -v node >/dev/null || ! node -e 'require("playwright-core"); require("three")' 2>/dev/null ||
    [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ]; then
    echo "SKIP: node, the npm packages playwright-core and three, or chromium are missing (scripts/install-deps.sh)"
    exit 77
fi

for tilt in 0 10; do
    cat >s$tilt.json <<JSON
{"scene": "population", "width": 48, "height": 40, "seed": 2, "rings": [{"theta_i": 45, "n": 12}],
 "population": {"tilt_max": $tilt}, "output": {"folder": "c$tilt", "formats": ["exr"]}}
JSON
    run_ok "synth, tilt up to $tilt degrees" "$SVBRDF" synth --quiet s$tilt.json
    mkdir -p g$tilt
    run_ok "export, tilt $tilt" "$SVBRDF" export c$tilt/truth --gltf g$tilt/sample.gltf
done

three() {   # GLTF THETA PHI EXPOSURE OUT.png
    if node "$SRCDIR/tests/gltf_threejs.js" "$1" 48 40 "$2" "$3" "$5" "$4" >tj.txt 2>&1; then
        return 0
    fi
    fail "three.js: $1 at $2 $3"
    sed 's/^/   | /' tj.txt
    return 1
}
for l in "45 30 0.5" "20 120 0.3" "75 10 1"; do
    set -- $l
    three g0/sample.gltf "$1" "$2" "$3" t.png || continue
    run_ok "render $l" "$SVBRDF" render c0/truth --light "$1" "$2" --srgb --scale "$3" --out r.png
    python3 "$SRCDIR/tests/png_psnr.py" t.png r.png 38 >psnr.txt &&
        pass "flat normals, light $1 $2: three.js vs svbrdf render: $(cat psnr.txt)" ||
        { fail "flat normals, light $1 $2"; cat psnr.txt; }
done
if three g0/sample.gltf 45 30 0.5 t.png; then
    run_ok "render at the mirrored azimuth" "$SVBRDF" render c0/truth --light 45 -30 --srgb --scale 0.5 --out m.png
    if python3 "$SRCDIR/tests/png_psnr.py" t.png m.png 30 >psnr.txt; then
        fail "three.js also matches the mirrored light: $(cat psnr.txt)"
    else
        pass "against the mirrored light: $(cat psnr.txt)"
    fi
fi
if three g10/sample.gltf 45 30 0.5 t.png; then
    run_ok "render, tilt 10" "$SVBRDF" render c10/truth --light 45 30 --srgb --scale 0.5 --out r.png
    python3 "$SRCDIR/tests/png_psnr.py" t.png r.png 0 >psnr.txt
    echo "reported, not asserted: normals tilted up to 10 degrees: $(cat psnr.txt)"
fi
finish
