#!/bin/sh
# bench/huge.sh [SIZE] [SMALL] [STAGE] [DEVICE]: makes a SIZE x SIZE (default
# 8192) and a SMALL x SMALL (default 2048), N = 20, 16-bit RGB synthetic
# capture (the `texture` scene), fits both with the same memory_limit_mb
# (BENCH_MEMORY_MB, default 1024) and prints, side by side, the throughput
# and the peak resident memory.  STAGE: `estimate` (default: DFT and Fourier
# estimates, minutes on a CPU) or `full` (the whole fit: hours at 8192 on
# a 2-core CPU; meant for a GPU).  Issue 4's goal: peak memory at SIZE
# within 10% of that at SMALL, throughput within 15%.  The captures take
# about 120 bytes of disk a pixel (20 16-bit RGB PNGs): 8 GB at 8192^2.
# Reported, never asserted.  Run from the build tree: sh bench/huge.sh
set -eu
size=${1:-8192}
small=${2:-2048}
stage=${3:-estimate}
device=${4:-default}
mem=${BENCH_MEMORY_MB:-1024}
top=$(cd "$(dirname "$0")/.." && pwd)
svbrdf=${SVBRDF:-$top/src/svbrdf}
base=${BENCH_DIR:-/tmp/svbrdf-huge}
only=
[ "$stage" = estimate ] && only=--estimate-only
for s in $small $size; do
    work=$base/$s
    mkdir -p "$work"
    if [ ! -f "$work/capture/fit.json" ]; then
        cat >"$work/synth.json" <<JSON
{"scene": "texture", "width": $s, "height": $s, "seed": 5, "rings": [{"theta_i": 45, "n": 20}],
 "noise": {"relative": 0.01}, "output": {"folder": "capture", "formats": ["exr"]}}
JSON
        echo "bench/huge: making the ${s}x${s} capture in $work/capture"
        "$svbrdf" synth --quiet --device "$device" --tile 64 "$work/synth.json"
    fi
    python3 -c "
import json; c = json.load(open('$work/capture/fit.json'))
c['memory_limit_mb'] = $mem; c['output'] = {'folder': '$work/maps', 'formats': ['exr']}
json.dump(c, open('$work/capture/bench.json', 'w'))"
    "$svbrdf" fit $only --device "$device" "$work/capture/bench.json" 2>"$work/log.txt" >/dev/null ||
        { cat "$work/log.txt"; exit 1; }
    rm -rf "$work/maps"
    rate=$(sed -n 's/^fit: [0-9]* pixels in [0-9.]* s (\([0-9]*\) px\/s).*/\1/p' "$work/log.txt")
    peak=$(sed -n 's/^fit: peak memory \([0-9]*\) MiB.*/\1/p' "$work/log.txt")
    bands=$(sed -n 's/.*, \([0-9]*\)-row bands.*/\1/p' "$work/log.txt")
    echo "${s}x${s}: $rate px/s, peak $peak MiB, $bands-row bands (memory_limit_mb $mem, $stage)"
    eval "rate_$s=$rate peak_$s=$peak"
done
eval "r1=\$rate_$small r2=\$rate_$size p1=\$peak_$small p2=\$peak_$size"
awk -v r1="$r1" -v r2="$r2" -v p1="$p1" -v p2="$p2" -v a="$size" -v b="$small" 'BEGIN {
    printf "%s vs %s: throughput %+.1f%%, peak memory %+.1f%% (goal: within 15%% and 10%%)\n",
           a, b, 100 * (r2 / r1 - 1), 100 * (p2 / p1 - 1) }'
