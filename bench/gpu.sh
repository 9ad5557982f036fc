#!/bin/sh
# gpu.sh [SIZE]: run on a GPU machine from the folder bench/gpu-prepare.sh
# made (it is carried there; nothing is installed).  Prints, and writes to
# $OUT (or ./gpu-results):
#   1. every OpenCL device (`svbrdf devices`);
#   2. the fit benchmark: a SIZE x SIZE (default 2048, 4 megapixels), N = 20,
#      RGB, GGX capture synthesised on the GPU, fitted on it end to end
#      (two loops), with pixels/s per stage, and the time the reader thread
#      spent decoding the PNGs beside the whole run's (issue 5's goals:
#      5,000,000 px/s for the fit kernels, end to end <= 2 x decode);
#   3. the GPU's maps of the carried 256 x 256 capture against PoCL's
#      (fitted where the bundle was made): `svbrdf compare --maps`;
#   4. the two-ring capture (ref2) fitted on the GPU in double precision
#      (fit.precision, docs/fit.md "Precision"), its time, and its maps
#      against PoCL's single-precision ones (skipped where the GPU has no
#      cl_khr_fp64: the fit says so).
# DEVICE (default gpu) picks the device; DEVICE=cpu runs it all on a CPU
# driver, as a rehearsal.
set -u
here=$(cd "$(dirname "$0")" && pwd)
size=${1:-2048}
device=${DEVICE:-gpu}
res=${OUT:-$here/gpu-results}
mkdir -p "$res"
export LD_LIBRARY_PATH="$here/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export SVBRDF_KERNEL_DIR="$here/share/kernels" SVBRDF_HTML_DIR="$here/share/html"
export SVBRDF_CACHE_DIR="$res/cache"
svbrdf="$here/bin/svbrdf"
# the ICD loader reads /etc/OpenCL/vendors; where the driver left no .icd
# there, name NVIDIA's library ourselves
if ! ls /etc/OpenCL/vendors/*.icd >/dev/null 2>&1 && [ -z "${OCL_ICD_VENDORS:-}" ]; then
    nv=$(ldconfig -p 2>/dev/null | awk '/libnvidia-opencl.so.1/ { print $NF; exit }')
    for d in /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/local/nvidia/lib64 /usr/lib; do
        [ -z "$nv" ] && [ -e "$d/libnvidia-opencl.so.1" ] && nv=$d/libnvidia-opencl.so.1
    done
    if [ -n "$nv" ]; then
        mkdir -p "$res/vendors"
        echo "$nv" >"$res/vendors/nvidia.icd"
        export OCL_ICD_VENDORS="$res/vendors"
        echo "gpu.sh: no /etc/OpenCL/vendors: using $nv"
    fi
fi
{
    echo "== devices"
    "$svbrdf" --version
    "$svbrdf" devices
    command -v nvidia-smi >/dev/null && nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv
} 2>&1 | tee "$res/devices.txt"

echo "== fit benchmark: ${size}x${size}, N = 20, ggx, on '$device'" | tee "$res/bench.txt"
cat >"$res/synth.json" <<JSON
{"scene": "population", "width": $size, "height": $size, "seed": 5,
 "rings": [{"theta_i": 45, "n": 20}], "distribution": "ggx",
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "output": {"folder": "capture", "formats": ["exr"]}}
JSON
t=$(date +%s.%N)
"$svbrdf" synth --quiet --device "$device" --tile 256 "$res/synth.json" 2>&1 | tee -a "$res/bench.txt"
echo "synth: $(echo "$(date +%s.%N) - $t" | bc 2>/dev/null || echo '?') s" | tee -a "$res/bench.txt"
rm -rf "$res/capture/truth"
# warm the program cache, so that the timed run is the fit alone
"$svbrdf" fit --quiet --device "$device" --tile 8 --out "$res/warm" "$res/capture/fit.json" \
    --estimate-only >/dev/null 2>&1
"$svbrdf" fit --quiet --device "$device" --out "$res/warm" "$here/ref/capture/fit.json" >/dev/null 2>&1
rm -rf "$res/warm"
t=$(date +%s.%N)
"$svbrdf" fit --device "$device" --out "$res/maps" "$res/capture/fit.json" 2>&1 | grep "^fit:" |
    tee -a "$res/bench.txt"
echo "end to end: $(echo "$(date +%s.%N) - $t" | bc 2>/dev/null || echo '?') s (the 'read' figure above is the PNG decoding)" |
    tee -a "$res/bench.txt"
rm -rf "$res/capture" "$res/maps"

: >"$res/compare.txt"
for r in ref ref2; do
    echo "== the GPU's maps of the reference capture $r against PoCL's ($(grep -o '"rings": [^]]*]' "$here/$r/synth.json"))" |
        tee -a "$res/compare.txt"
    "$svbrdf" fit --device "$device" --out "$res/$r-gpu" "$here/$r/capture/fit.json" 2>&1 |
        grep "^fit: [0-9]* pixels" | tee -a "$res/compare.txt"
    "$svbrdf" compare --maps "$here/$r/pocl" "$res/$r-gpu" 2>&1 | tee -a "$res/compare.txt"
    rm -rf "$res/$r-gpu"
done
echo "== the two-ring reference capture ref2 in double precision on the GPU, against PoCL's single" | tee "$res/double.txt"
sed 's/"fit":[[:space:]]*{/"fit": {"precision": "double", /' "$here/ref2/capture/fit.json" >"$here/ref2/capture/fit_double.json"
if "$svbrdf" fit --device "$device" --out "$res/ref-double" "$here/ref2/capture/fit_double.json" >"$res/double.log" 2>&1; then
    grep -E "^fit: ([0-9]* pixels|device time|.*per work-item)" "$res/double.log" | tee -a "$res/double.txt"
    "$svbrdf" compare --maps "$here/ref2/pocl" "$res/ref-double" 2>&1 | tee -a "$res/double.txt"
else
    tail -3 "$res/double.log" | tee -a "$res/double.txt"
fi
rm -rf "$res/ref-double" "$here/ref2/capture/fit_double.json"
rm -rf "$res/cache"
echo "gpu.sh: results in $res"
