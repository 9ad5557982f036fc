#!/bin/sh
# The synthetic renderer (kernels/synth.cl on the OpenCL device) agrees code
# for code with an independent double-precision evaluation of MODEL.md
# (tests/synth_check.c) from the ground-truth maps, for every distribution,
# tilted normals, several rings of either sense, gray and RGB, 8 and 16 bits,
# linear and sRGB transfer with a black level.
. "$SRCDIR/tests/lib.sh"

synth() { # NAME JSON-BODY
    echo "{$2, \"output\": {\"folder\": \"$1\", \"formats\": [\"exr\"]}}" >"$1.json"
    run_ok "synth $1" "$SVBRDF" synth --quiet "$1.json"
    if "$TOOLS/synth_check" "$1"; then pass "$1 matches MODEL.md"; else fail "$1 differs from MODEL.md"; fi
}
synth ggx_tilted '"scene": "tilted", "width": 40, "height": 30, "distribution": "ggx", "rings": [{"theta_i": 45, "n": 20, "phi0": 10}]'
synth beckmann_pop '"scene": "population", "width": 32, "height": 24, "distribution": "beckmann", "population": {"tilt_max": 15}, "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10, "phi0": 18, "sense": -1}]'
synth exppow_disc '"scene": "disc", "width": 36, "height": 36, "distribution": "exppow", "p": 1.6, "rings": [{"theta_i": 50, "n": 17, "sense": -1}]'
synth gray8_srgb '"scene": "stripes", "width": 30, "height": 20, "channels": 1, "bit_depth": 8, "transfer": "srgb", "black_level": 4, "rings": [{"theta_i": 45, "n": 12}]'
synth lin16_black '"scene": "uniform", "width": 16, "height": 8, "black_level": 2000, "rings": [{"theta_i": 70, "n": 64, "phi0": -90}]'
finish
