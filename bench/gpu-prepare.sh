#!/bin/sh
# bench/gpu-prepare.sh [OUT]: makes the folder to carry to a GPU machine that
# has an NVIDIA driver but no packages and no network (default
# bench/gpu-bundle, under 64 MiB):
#   bin/svbrdf      a build without OpenCV and MPI (fewer libraries to carry)
#   lib/            every shared library it needs, copied from this machine's
#                   Debian packages (found by ldd; the C library itself
#                   excepted), the OpenCL ICD loader among them
#   share/kernels, share/html
#   ref/, ref2/     a 256 x 256, N = 20 one-ring capture and a 128 x 128
#                   two-ring one (10 + 10), with their maps fitted here on
#                   PoCL, for the cross-device comparison
#   gpu.sh          the script to run there (bench/gpu.sh)
# Run from the source tree after ./configure && make.  Then, with the device
# tool: carry bench/gpu-bundle and run `sh bench/gpu-bundle/gpu.sh`.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$top/bench/gpu-bundle}
build=$(mktemp -d /tmp/svbrdf-gpu-build.XXXXXX)
trap 'rm -rf "$build"' EXIT
rm -rf "$out"
mkdir -p "$out/bin" "$out/lib" "$out/share" "$out/ref"
echo "gpu-prepare: building without OpenCV and MPI in $build"
# a clean copy of the sources (the tree here may be configured already)
mkdir -p "$build/tree"
(cd "$top" && git ls-files -co --exclude-standard | tar -cf - -T -) | tar -xf - -C "$build/tree"
(cd "$build/tree" && ./bootstrap && ./configure -q --without-opencv --without-libtiff --without-mpi &&
    make -s -j"$(nproc)" src/svbrdf) >"$build/log.txt" 2>&1 || { tail -20 "$build/log.txt"; exit 1; }
cp "$build/tree/src/svbrdf" "$out/bin/"
strip "$out/bin/svbrdf" 2>/dev/null || true
# the libraries, but not glibc's own (the GPU machine has its own C library)
ldd "$out/bin/svbrdf" | awk '/=> \// { print $3 }' | while read -r lib; do
    case $(basename "$lib") in
        libc.so*|libm.so*|libpthread.so*|libdl.so*|librt.so*|ld-linux*) ;;
        *) cp -L "$lib" "$out/lib/" ;;
    esac
done
cp -r "$top/kernels" "$top/html" "$out/share/"
cp "$top/bench/gpu.sh" "$out/gpu.sh"
echo "gpu-prepare: the reference capture and its PoCL maps"
cat >"$out/ref/synth.json" <<'JSON'
{"scene": "population", "width": 256, "height": 256, "seed": 5,
 "rings": [{"theta_i": 45, "n": 20}], "distribution": "ggx",
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "output": {"folder": "capture", "formats": ["exr"]}}
JSON
# and two rings, where the capture determines every map: there the GPU's
# and PoCL's maps must agree; on one ring they may part along the ridge
# (docs/fit.md, "Lanes")
mkdir -p "$out/ref2"
cat >"$out/ref2/synth.json" <<'JSON'
{"scene": "population", "width": 128, "height": 128, "seed": 6,
 "rings": [{"theta_i": 30, "n": 10}, {"theta_i": 60, "n": 10}], "distribution": "ggx",
 "noise": {"relative": 0.01}, "population": {"tilt_max": 15},
 "output": {"folder": "capture", "formats": ["exr"]}}
JSON
for r in ref ref2; do
    SVBRDF_KERNEL_DIR="$out/share/kernels" "$out/bin/svbrdf" synth --quiet --device pthread "$out/$r/synth.json"
    SVBRDF_KERNEL_DIR="$out/share/kernels" "$out/bin/svbrdf" fit --device pthread --out "$out/$r/pocl" \
        "$out/$r/capture/fit.json" 2>"$out/$r/pocl.log" >/dev/null
    rm -rf "$out/$r/capture/truth"
    grep "^fit: [0-9]* pixels" "$out/$r/pocl.log"
done
du -sh "$out"
