#!/bin/sh
# bench/simd.sh [PLATFORM [DEVICE [REPS]]]: what float SIMD across pixels
# gains on an OpenCL device.  Builds bench/simd/host.c and times the trial
# cost of one LM iteration (bench/simd/cost.cl, GGX, 20 lights) with W = 1,
# 4, 8 and 16 pixels per work-item.  Reported, never asserted.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
work=${BENCH_DIR:-/tmp/svbrdf-bench-simd}
mkdir -p "$work"
${CC:-cc} -O2 -std=c99 -D_POSIX_C_SOURCE=200809L -Wall -o "$work/simd_host" "$top/bench/simd/host.c" -lOpenCL -lm
"$work/simd_host" "$top/bench/simd/cost.cl" "${1:-0}" "${2:-0}" "${3:-50}"
