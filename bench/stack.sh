#!/bin/sh
# bench/stack.sh [PAGES] [SIZE]: a two-ring capture of PAGES photographs
# (default 256, an even number up to 512) of SIZE x SIZE pixels (default
# 32: the pages' directories, not their pixels, are what is timed), saved
# as PNGs and as one multi-page TIFF with a thumbnail after every page;
# prints the seconds of `svbrdf fit --dry-run` and of the fit for each,
# and whether the maps agree byte for byte.  A stack's every page is found
# through the file's chain of directories (src/tiffhead.c, libtiff): this
# shows what that costs beside the PNGs.  Reported, never asserted.  Run
# from the build tree: sh bench/stack.sh
set -eu
pages=${1:-256}
size=${2:-32}
top=$(cd "$(dirname "$0")/.." && pwd)
svbrdf=${SVBRDF:-$top/src/svbrdf}
work=${BENCH_DIR:-/tmp/svbrdf-stack}/$pages-$size
half=$((pages / 2))
[ $((half * 2)) -eq "$pages" ] && [ "$half" -ge 1 ] && [ "$half" -le 256 ] ||
    { echo "bench/stack: PAGES must be even, 2 to 512" >&2; exit 2; }
rm -rf "$work"
mkdir -p "$work"
cat >"$work/synth.json" <<JSON
{"scene": "disc", "width": $size, "height": $size, "seed": 1, "noise": {"relative": 0.005},
 "rings": [{"theta_i": 30, "n": $half}, {"theta_i": 60, "n": $half, "phi0": 1}], "output": {"folder": "cap"}}
JSON
"$svbrdf" synth --quiet "$work/synth.json"
python3 "$top/tests/make_tiff.py" stack "$work/stack.tif" "$work"/cap/capture_*.png --thumbnails
python3 - "$work" <<'PY'
import json, sys
w = sys.argv[1]
c = json.load(open(w + '/cap/fit.json'))
for name, inputs in (('png', c['inputs']), ('stack', {'stack': '../stack.tif'})):
    c['inputs'] = inputs
    c['output'] = {'folder': '../maps_' + name, 'formats': ['exr']}
    json.dump(c, open(f'{w}/cap/fit_{name}.json', 'w'))
PY
# milliseconds of `svbrdf fit --quiet ARGS`
millis() {
    t0=$(date +%s%N)
    "$svbrdf" fit --quiet "$@" >/dev/null
    echo $((($(date +%s%N) - t0) / 1000000))
}
echo "bench/stack: $pages photographs of ${size}x$size, two rings ($(nproc) cores)"
for name in png stack; do
    dry=$(millis --dry-run "$work/cap/fit_$name.json")
    fit=$(millis "$work/cap/fit_$name.json")
    printf '  %-44s dry-run %6d ms   fit %6d ms\n' \
        "$([ $name = png ] && echo "$pages PNGs" || echo "one TIFF, $pages pages + $pages thumbnails")" "$dry" "$fit"
done
same=yes
for f in "$work"/maps_png/*.exr; do
    cmp -s "$f" "$work/maps_stack/$(basename "$f")" || same=no
done
echo "  maps byte-identical: $same"
