#!/bin/sh
# bench/gpu-prepare.sh [OUT]: makes the folder to carry to a GPU machine that
# has an NVIDIA driver but no packages and no network (default
# bench/gpu-bundle, under 64 MiB):
#   bin/svbrdf      a build without OpenCV and MPI (fewer libraries to carry)
#   lib/            every shared library it needs, copied from this machine's
#                   Debian packages (found by ldd; the C library itself
#                   excepted), the OpenCL ICD loader among them
#   share/kernels, share/html
#   ref/            a 256 x 256, N = 20 capture and its maps fitted here on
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
(cd "$build/tree" && ./bootstrap && ./configure -q --without-opencv --without-mpi &&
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
SVBRDF_KERNEL_DIR="$out/share/kernels" "$out/bin/svbrdf" synth --quiet --device pthread "$out/ref/synth.json"
SVBRDF_KERNEL_DIR="$out/share/kernels" "$out/bin/svbrdf" fit --device pthread --out "$out/ref/pocl" \
    "$out/ref/capture/fit.json" 2>"$out/ref/pocl.log" >/dev/null
rm -rf "$out/ref/capture/truth"
grep "^fit: [0-9]* pixels" "$out/ref/pocl.log"
du -sh "$out"
