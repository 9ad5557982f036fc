#!/bin/sh
# Bad environments (issue 7): no OpenCL platform at all (the ICD loader
# pointed at an empty vendor folder), and a kernel that fails to build (a
# copy of kernels/ with a syntax error, through SVBRDF_KERNEL_DIR): a clear
# message (the build log shown), a non-zero exit, no output under a final
# name; both fail before any band is fitted, so once the cause is fixed the
# same command runs (`--resume` is for runs stopped part-way:
# tests/test_full_disk.sh, tests/test_resume.sh).
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "uniform", "width": 16, "height": 8, "rings": [{"theta_i": 45, "n": 8}],
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json

mkdir -p no-vendors
OCL_ICD_VENDORS="$work/no-vendors"
export OCL_ICD_VENDORS
expect_error "devices without an OpenCL platform" none "no OpenCL device found: install an OpenCL driver" \
    "$SVBRDF" devices
expect_error "fit without an OpenCL platform" c/maps "no OpenCL device found" "$SVBRDF" fit c/fit.json
unset OCL_ICD_VENDORS

cp -r "$SRCDIR/kernels" broken
# an unbalanced parenthesis in front of the DFT kernel
sed 's/^__kernel void sv_dft(/__kernel void sv_broken(int x {}\n__kernel void sv_dft(/' \
    "$SRCDIR/kernels/dft.cl" >broken/dft.cl
cmp -s broken/dft.cl "$SRCDIR/kernels/dft.cl" && fail "the kernel was not broken"
SVBRDF_KERNEL_DIR="$work/broken" SVBRDF_CACHE_DIR="$work/cache" \
    expect_error "a kernel that does not build" c/maps "dft.cl: build failed on" "$SVBRDF" fit c/fit.json
grep -q "build log:" err.txt && grep -q "error" err.txt && pass "the build log is shown" ||
    fail "no build log in the message"
run_ok "fixed: the same command runs" "$SVBRDF" fit c/fit.json
[ -f c/maps/maps.json ] && pass "maps written" || fail "no maps after the fix"
finish
