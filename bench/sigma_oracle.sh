#!/bin/sh
# bench/sigma_oracle.sh [SEED] [SAMPLE] [DRAWS]: issue 3's one-ring check on
# sigma_alpha_x, against the best any sigma_alpha_x could do. Makes
# tests/test_fit_one_ring.sh's N = 20 GGX capture (seed SEED, default 121),
# fits it, prints what the engine's sigma_alpha_x / alpha_x > 0.1 and
# relight_uncertain flag of the pixels relit worse than 10%
# (tests/relight_check), then bench/sigma_oracle.py's figure for the exact
# spread of the fit (SAMPLE pixels, DRAWS noise draws each; defaults 200
# and 30: about 50 minutes on one core). Reported, never asserted. Run
# from the build tree after `make check` has built the test tools.
set -eu
seed=${1:-121}
sample=${2:-200}
draws=${3:-30}
top=$(cd "$(dirname "$0")/.." && pwd)
svbrdf=${SVBRDF:-$top/src/svbrdf}
tools=${TOOLS:-$top/tests}
for t in relight_check dump_pixels; do
    [ -x "$tools/$t" ] || { echo "bench/sigma_oracle: $tools/$t not built (make tests/$t)" >&2; exit 2; }
done
work=${BENCH_DIR:-/tmp/svbrdf-sigma-oracle-$seed}
mkdir -p "$work"
cd "$work"
cat >synth.json <<JSON
{"scene": "population", "width": 100, "height": 100, "seed": $seed,
 "rings": [{"theta_i": 45, "n": 20, "phi0": 5}], "distribution": "ggx", "noise": {"relative": 0.01},
 "population": {"alpha_y": [0.05, 0.5], "anisotropy": [1.25, 4], "peak_ratio": [1, 10], "tilt_max": 15},
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
rm -rf c
"$svbrdf" synth --quiet synth.json
"$svbrdf" fit --quiet c/fit.json
"$tools/relight_check" c/maps c/truth --relight --flag-coverage 0.1 0 --relight-flag-coverage 0.1 0 || true
"$tools/dump_pixels" c/fit.json c/maps c/truth 1 >dump.txt
/usr/bin/python3 "$top/bench/sigma_oracle.py" dump.txt "$sample" "$draws" "$seed"
