#!/bin/sh
# report.html and viewer.html in a real browser (issue 6): headless Chromium
# (Debian's, driven by the npm package playwright-core) opens both with no
# console error; the viewer's canvas at a given light and view matches
# `svbrdf render --srgb` for the same directions at >= 35 dB PSNR, for ggx
# fitted maps and exppow ground truth (p = 2.2: the shader's own Gamma); a
# screenshot against the render at another light (the azimuth mirrored)
# stays far below, so the comparison can tell them apart.
. "$SRCDIR/tests/lib.sh"

NODE_PATH=$(npm root -g 2>/dev/null) && export NODE_PATH
if ! command -v node >/dev/null || ! node -e 'require("playwright-core")' 2>/dev/null ||
    [ ! -x "${CHROMIUM:-/usr/bin/chromium}" ]; then
    echo "SKIP: node, the npm package playwright-core or chromium is missing (scripts/install-deps.sh installs them)"
    exit 77
fi

for dist in ggx exppow; do
    # exppow with p = 2.2, so the shader's Gamma(1 + 1/p) is not Gamma(2) = 1
    cat >s_$dist.json <<JSON
{"scene": "population", "width": 48, "height": 40, "seed": 3, "distribution": "$dist", "p": 2.2,
 "rings": [{"theta_i": 45, "n": 12}], "population": {"tilt_max": 10},
 "output": {"folder": "c_$dist", "formats": ["exr"]}}
JSON
    run_ok "synth $dist" "$SVBRDF" synth --quiet s_$dist.json
done
run_ok "fit ggx" "$SVBRDF" fit --quiet c_ggx/fit.json
run_ok "report ggx" "$SVBRDF" report c_ggx/maps --capture c_ggx/fit.json
run_ok "report exppow truth" "$SVBRDF" report c_exppow/truth --capture c_exppow/fit.json

check() {   # MAPS LT LP VT VP
    maps=$1 tag=$(echo "$1" | tr / _)_$2_$3_$4_$5
    if node "$SRCDIR/tests/browser_check.js" "$maps/report.html" "$maps/viewer.html" "$2" "$3" "$4" "$5" \
        "shot_$tag.png" >br.txt 2>&1; then
        pass "$maps: both pages drawn, no console error ($(grep 'polar plots' br.txt))"
    else
        fail "$maps: browser"
        sed 's/^/   | /' br.txt
        return
    fi
    run_ok "render $maps" "$SVBRDF" render "$maps" --light "$2" "$3" --view "$4" "$5" --srgb --out "ref_$tag.png"
    python3 "$SRCDIR/tests/png_psnr.py" "shot_$tag.png" "ref_$tag.png" 35 >psnr.txt &&
        pass "viewer vs render: $(cat psnr.txt)" || { fail "viewer vs render"; cat psnr.txt; }
}
check c_ggx/maps 60 135 20 30
check c_ggx/maps 30 -70 0 0
check c_exppow/truth 45 10 15 200
run_ok "render at the mirrored azimuth" "$SVBRDF" render c_ggx/maps --light 60 -135 --view 20 30 --srgb --out mirrored.png
if python3 "$SRCDIR/tests/png_psnr.py" shot_c_ggx_maps_60_135_20_30.png mirrored.png 35 >psnr.txt; then
    fail "the screenshot also matches the render at the mirrored light: $(cat psnr.txt)"
else
    pass "against the mirrored light: $(cat psnr.txt)"
fi
finish
