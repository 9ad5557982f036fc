#!/bin/sh
# bench/fit.sh [SIZE] [DEVICE]: times `svbrdf fit` on a SIZE x SIZE (default
# 1024), N = 20, RGB, GGX synthetic capture (population scene, 1% noise) and
# reports pixels/s, the time per stage, peak resident memory and the device.
# Reported, never asserted. Run from the build tree: sh bench/fit.sh 1024 0
set -eu
size=${1:-1024}
device=${2:-default}
top=$(cd "$(dirname "$0")/.." && pwd)
svbrdf=${SVBRDF:-$top/src/svbrdf}
work=${BENCH_DIR:-/tmp/svbrdf-bench-$size}
mkdir -p "$work"
cat >"$work/synth.json" <<JSON
{"scene": "population", "width": $size, "height": $size, "seed": 5,
 "rings": [{"theta_i": 45, "n": 20}], "distribution": "ggx",
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "output": {"folder": "capture", "formats": ["exr"]}}
JSON
# a capture left by another build (another synth, another fit.json) is made
# again: its stamp is the recipe and the binary's checksum
stamp=$( (cat "$work/synth.json"; cksum <"$svbrdf") | cksum)
if [ ! -f "$work/capture/fit.json" ] || [ "$(cat "$work/capture/.bench-stamp" 2>/dev/null)" != "$stamp" ]; then
    echo "bench/fit: making the ${size}x${size} capture in $work/capture"
    rm -rf "$work/capture"
    "$svbrdf" synth --quiet --device "$device" --tile 128 "$work/synth.json"
    echo "$stamp" >"$work/capture/.bench-stamp"
fi
# warm the kernel cache so the timing is the fit alone
"$svbrdf" fit --quiet --device "$device" --out "$work/warm" "$work/capture/fit.json" >/dev/null
rm -rf "$work/warm"
if [ -x /usr/bin/time ]; then
    /usr/bin/time -v "$svbrdf" fit --device "$device" --tile 128 --out "$work/maps" "$work/capture/fit.json" \
        2>"$work/log.txt" >/dev/null || { cat "$work/log.txt"; exit 1; }
else
    "$svbrdf" fit --device "$device" --tile 128 --out "$work/maps" "$work/capture/fit.json" 2>"$work/log.txt" >/dev/null
fi
grep "^fit:" "$work/log.txt"
grep -E "Maximum resident set size|Elapsed \(wall" "$work/log.txt" || true
