#!/bin/sh
# The full fit on a noise-free one-ring capture (N = 20, theta_i 45, GGX,
# tilt up to 15 deg) reproduces its input and finds phi_a and the normal.
# Issue 3 asks for 99% of pixels within 1e-3 relative RMS, phi_a within
# 0.05 deg and the normal within 0.1 deg (measured: 100%, 100%, 99.5%).
# Beckmann and exppow (p = 1) on float (OpenEXR) captures rendered in
# double precision, so free of quantisation and of float arithmetic (which
# is 1e-5 of a sharp lobe's peak), fitted in double with fit.ks_max raised
# for the sharp lobes the ring sees by their tails, tolerance 1e-12 and up
# to 1000 iterations (long curved valleys): the signal, phi_a and the normal
# on 99% (measured: Beckmann 99.9%, 99.4%, 99.9%; exppow 99.9%, 99.1%,
# 99.9%).  Rendered and fitted in float, phi_a reaches 98.6% and 97.9% (docs/fit.md,
# "Precision").
# And a 16-bit Beckmann capture fitted with the defaults alone (a
# hand-written fit.json without synth's retry_residual, so the retry level
# is 0.02, a hundred times the residual of a right basin): the structure
# test (fit.retry_correlation, docs/fit.md "Starts") gives the pixels left
# in wrong basins below that level their extra starts.  Measured: signal
# 99.31%, normal 99.27%, phi_a 97.95% (without the test: 89.4%, 88.4%, 88.5%;
# without the grid's points of two more normals: 99.25%, 99.21%, 97.89%).
. "$SRCDIR/tests/lib.sh"

# population NAME DIST EXTRA: the population capture (100 x 100, one ring
# of 20 at 45 degrees, tilt up to 15 deg, no noise) into folder NAME, with
# EXTRA synth keys
population() {
    cat >"$1.json" <<JSON
{"scene": "population", "width": 100, "height": 100, "seed": 7, $3
 "rings": [{"theta_i": 45, "n": 20}], "distribution": "$2", "population": {"tilt_max": 15},
 "output": {"folder": "$1", "formats": ["exr"]}}
JSON
    run_ok "synth $1 ($2)" "$SVBRDF" synth --quiet "$1.json"
}

# accurate LABEL FOLDER SIGNAL NORMAL PHI_A: the re-rendered signal within
# 1e-3, the normal within 0.1 deg and phi_a within 0.05 deg on at least
# those fractions of the pixels of FOLDER's maps
accurate() {
    "$TOOLS/relight_check" "$2/maps" "$2/truth" --rings "$2/fit.json" --frac-within 1e-3 "$3" &&
        pass "$1: signal reproduced" || fail "$1: signal reproduced"
    "$TOOLS/mapstat" normal "$2/maps/normal.exr" "$2/truth/normal.exr" --frac-within 0.1 "$4" &&
        pass "$1: normal" || fail "$1: normal"
    "$TOOLS/mapstat" angle-pi "$2/maps/phi_a.exr" "$2/truth/phi_a.exr" --frac-within 0.05 "$5" &&
        pass "$1: phi_a" || fail "$1: phi_a"
}

population c ggx ""
run_ok "fit" "$SVBRDF" fit c/fit.json
grep "^fit:" err.txt | tail -3
accurate ggx c 0.99 0.99 0.99

# A float capture of distribution $1, rendered in double, into folder $2:
# the signal, the normal and phi_a on 99% of pixels.
float_capture() {
    population "$2" "$1" '"bit_depth": 32, "precision": "double",'
    # sharp lobes that the ring sees by their tails need ks far above the
    # default bound (docs/fit.md, "Why ks may be huge")
    sed 's/"retry_residual"/"ks_max": 1e17, "tolerance": 1e-12, "max_iterations": 1000, "retry_residual"/' \
        "$2/fit.json" >"$2/fit_ks.json"
    grep -q '"precision":.*"double"' "$2/fit.json" &&
        pass "$1: synth's fit.json asks for double" || fail "$1: synth's fit.json asks for double"
    run_ok "fit $1" "$SVBRDF" fit "$2/fit_ks.json"
    grep "^fit:" err.txt | tail -3
    grep -q "per work-item, in double precision" err.txt &&
        pass "$1: fitted in double" || fail "$1: fitted in double"
    accurate "$1" "$2" 0.99 0.99 0.99
}
float_capture beckmann b
float_capture exppow e

# 16-bit Beckmann, fitted with the defaults alone
population d beckmann ""
sed 's/"retry_residual":[^,}]*,*//' d/fit.json >d/fit_defaults.json
grep -q retry_residual d/fit_defaults.json && fail "fit_defaults.json still sets retry_residual"
run_ok "fit beckmann with the defaults" "$SVBRDF" fit --quiet d/fit_defaults.json
accurate "beckmann, defaults" d 0.985 0.985 0.97
finish
