# lib.sh: helpers for the shell tests.  Each test works in its own folder
# under $WORKDIR (the build tree), never in the source tree.
set -u
name=$(basename "$0" .sh)
work="$WORKDIR/$name"
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 99
failures=0

# python3 on the PATH may be a version manager's shim (pyenv's is a bash
# script costing 0.2-0.3 s a start, and the tests start python3 hundreds
# of times: a minute of test_opencv_inputs.sh alone): the interpreter is
# resolved once and called directly, the same one the shim would run.
SV_PYTHON3=$(command python3 -c 'import sys; print(sys.executable)' 2>/dev/null) || SV_PYTHON3=
if [ -n "$SV_PYTHON3" ] && [ -x "$SV_PYTHON3" ]; then
    python3() { "$SV_PYTHON3" "$@"; }
fi

fail() {
    echo "FAIL: $*"
    failures=$((failures + 1))
}

pass() {
    echo "ok: $*"
}

# run_ok DESCRIPTION CMD...: the command must succeed.
run_ok() {
    desc=$1
    shift
    if "$@" >"$work/out.txt" 2>"$work/err.txt"; then
        pass "$desc"
    else
        fail "$desc: exit $?"
        sed 's/^/   | /' "$work/err.txt" | head -20
    fi
}

# expect_error DESCRIPTION OUTDIR MESSAGE CMD...: the command must fail with a
# non-zero exit, print MESSAGE (a fixed string) on stderr, and leave no file
# in OUTDIR (the bands kept for --resume in .svbrdf-bands/ are no output).
expect_error() {
    desc=$1 outdir=$2 msg=$3
    shift 3
    "$@" >"$work/out.txt" 2>"$work/err.txt"
    rc=$?
    if [ "$rc" -eq 0 ]; then
        fail "$desc: exit 0, expected an error"
    elif ! grep -qF -- "$msg" "$work/err.txt"; then
        fail "$desc: message does not contain '$msg'"
        sed 's/^/   | /' "$work/err.txt" | head -5
    elif [ -d "$outdir" ] && [ -n "$(find "$outdir" -type f ! -path '*/.svbrdf-bands/*' | head -1)" ]; then
        fail "$desc: left files in $outdir: $(find "$outdir" -type f ! -path '*/.svbrdf-bands/*' | head -3 | tr '\n' ' ')"
    else
        pass "$desc: exit $rc, '$(head -1 "$work/err.txt" | cut -c1-150)'"
    fi
}

# inputs_with FILE: the 20 images cap/capture_00.png .. _19.png as JSON list
# items, the fourth (inputs[3]) replaced by FILE.
inputs_with() {
    i=0 sep=
    while [ $i -lt 20 ]; do
        f=$(printf 'cap/capture_%02d.png' $i)
        [ $i -eq 3 ] && f=$1
        printf '%s"%s"' "$sep" "$f"
        sep=', '
        i=$((i + 1))
    done
}

# same_maps DIR_A DIR_B DESCRIPTION: every OpenEXR map of A has a
# byte-identical twin in B.
same_maps() {
    bad=
    for f in "$1"/*.exr; do
        cmp -s "$f" "$2/$(basename "$f")" || bad="$bad $(basename "$f")"
    done
    [ -z "$bad" ] && pass "$3: every map byte-identical" || fail "$3: differ:$bad"
}

# fit_json_for NAME DIR EXT: NAME/fit_DIR.json, synth's NAME/fit.json for
# the images NAME/DIR/capture_*.EXT, its maps in NAME/maps_DIR.
fit_json_for() {
    sed "s|capture_%02d.png|$2/capture_%02d.$3|; s|\"folder\":[[:space:]]*\"maps\"|\"folder\": \"maps_$2\"|" \
        $1/fit.json >$1/fit_$2.json
}

# stripes_converted NAME CHANNELS BITS EXT LABEL CONVERT...: a small stripes
# capture (three colours, so a channel exchange shows) written by synth as
# PNG into NAME, each image converted by "CONVERT... IN.png OUT" into
# NAME/EXT/capture_*.EXT; fitted as PNG and as converted (NAME/fit_EXT.json,
# maps in NAME/maps_EXT), the two sets of maps must be byte-identical.
stripes_converted() {
    sc_name=$1 sc_ch=$2 sc_bits=$3 sc_ext=$4 sc_label=$5
    shift 5
    cat >$sc_name.json <<JSON
{"scene": "stripes", "width": 24, "height": 16, "channels": $sc_ch, "bit_depth": $sc_bits,
 "noise": {"relative": 0.01}, "rings": [{"theta_i": 45, "n": 12}], "output": {"folder": "$sc_name"}}
JSON
    run_ok "synth $sc_name" "$SVBRDF" synth --quiet $sc_name.json
    mkdir -p $sc_name/$sc_ext
    for f in $sc_name/capture_*.png; do
        "$@" "$f" "$sc_name/$sc_ext/$(basename "$f" .png).$sc_ext" || fail "$1 $f"
    done
    fit_json_for $sc_name $sc_ext $sc_ext
    run_ok "fit $sc_name (PNG)" "$SVBRDF" fit --quiet $sc_name/fit.json
    run_ok "fit $sc_name ($sc_label)" "$SVBRDF" fit --quiet $sc_name/fit_$sc_ext.json
    bad=
    for f in $sc_name/maps/*.exr $sc_name/maps/*.png; do
        cmp -s "$f" "$sc_name/maps_$sc_ext/$(basename "$f")" || bad="$bad $(basename "$f")"
    done
    [ -z "$bad" ] && pass "$sc_name: $sc_label maps identical to PNG maps" || fail "$sc_name: $sc_label maps differ:$bad"
}

# white_png FILE: a 24 x 16 white 8-bit gray PNG (tests/make_png_layouts.py),
# the stripes captures' size, to be made a cut-out mask
white_png() {
    python3 - "$1" <<'PY' || fail "write the white mask $1"
import os, sys
sys.path.insert(0, os.path.join(os.environ['SRCDIR'], 'tests'))
from make_png_layouts import png
open(sys.argv[1], 'wb').write(png(24, 16, 8, 0, [[(255,)] * 24] * 16))
PY
}

# cutout_fits NAME MASK LABEL: NAME's 24 x 16 capture fitted with the mask
# image MASK (white, its first column transparent): background there and
# fitted everywhere else
cutout_fits() {
    sed "s|^{|{\"mask\": \"../$2\",|" $1/fit.json >$1/fit_cutout.json
    run_ok "fit with a $3 cut-out mask" "$SVBRDF" fit --quiet --out $1/maps_cutout $1/fit_cutout.json
    "$TOOLS/flagfrac" $1/maps_cutout/flags.exr 0 1 8 --min 1 && pass "$3 mask: transparent is background" ||
        fail "$3 mask: transparent is background"
    "$TOOLS/flagfrac" $1/maps_cutout/flags.exr 1 24 8 --max 0 && pass "$3 mask: opaque white is fitted" ||
        fail "$3 mask: opaque white is fitted"
}

# rough_capture NAME W H: synthesises NAME/, W x H pixels of a material
# rougher than the one-ring rule's centre (issue 3's population but for
# alpha_y, 0.3-0.7; normals tilted up to 15 degrees, so that some pixels'
# roughness is determined), one ring of 20 at 45 degrees, 1% noise, seed 140:
# the fit refits it, centred on it (fit.one_ring_rule.recentre, docs/fit.md)
rough_capture() {
    cat >"$1.json" <<JSON
{"scene": "population", "width": $2, "height": $3, "seed": 140, "rings": [{"theta_i": 45, "n": 20}],
 "noise": {"relative": 0.01}, "output": {"folder": "$1", "formats": ["exr"]},
 "population": {"alpha_y": [0.3, 0.7], "anisotropy": [1.25, 4], "peak_ratio": [1, 10], "tilt_max": 15}}
JSON
    run_ok "synth a rough material, $2 x $3" "$SVBRDF" synth --quiet "$1.json"
}

# killed_after_bands DIR N CMD...: runs CMD in the background until
# DIR/.svbrdf-bands holds N band files (30 s at most), then kills it without
# warning (SIGKILL), as a power cut or the OOM killer would
killed_after_bands() {
    kdir=$1 kn=$2
    shift 2
    "$@" >/dev/null 2>&1 &
    kpid=$!
    for i in $(seq 1 600); do
        [ "$(ls "$kdir/.svbrdf-bands" 2>/dev/null | grep -c '^band_')" -ge "$kn" ] && break
        sleep 0.05
    done
    kill -9 $kpid 2>/dev/null
    wait $kpid 2>/dev/null
}

# median_residual: the "median relative residual" of the fit whose
# messages err.txt holds (run_ok's)
# two_ring_accuracy MAPS TRUTH RESIDUAL: issue 3's two-ring bounds (alpha_x,
# alpha_y median 1% and p95 5%, ks 2%, kd 3%, phi_a 0.15 deg, the normal
# 0.5 deg) and the last fit's median relative residual at most RESIDUAL:
# exit 0 if all hold, 1 if not (each figure printed).
two_ring_accuracy() {
    res=$(median_residual)
    "$TOOLS/mapstat" relative "$1/alpha_x.exr" "$2/alpha_x.exr" --median-max 0.01 --p95-max 0.05 &&
        "$TOOLS/mapstat" relative "$1/alpha_y.exr" "$2/alpha_y.exr" --median-max 0.01 --p95-max 0.05 &&
        "$TOOLS/mapstat" relative "$1/ks.exr" "$2/ks.exr" --median-max 0.02 &&
        "$TOOLS/mapstat" relative "$1/kd.exr" "$2/kd.exr" --median-max 0.03 &&
        "$TOOLS/mapstat" angle-pi "$1/phi_a.exr" "$2/phi_a.exr" --median-max 0.15 &&
        "$TOOLS/mapstat" normal "$1/normal.exr" "$2/normal.exr" --median-max 0.5 &&
        awk -v r="${res:-1}" -v m="$3" 'BEGIN { printf "median relative residual %s\n", r; exit !(r <= m) }'
}

# one_ring_bounds MAPS TRUTH: phi_a and the normal within issue 3's
# one-ring bounds (median and p95: 0.15 and 1 degree, 0.5 and 2 degrees).
one_ring_bounds() {
    "$TOOLS/mapstat" angle-pi "$1/phi_a.exr" "$2/phi_a.exr" --median-max 0.15 --p95-max 1 &&
        "$TOOLS/mapstat" normal "$1/normal.exr" "$2/normal.exr" --median-max 0.5 --p95-max 2
}

# taken_for_distant CONFIG DIR OFF WHAT: a capture whose lights or camera
# are near (0.5% noise) fitted with --set OFF into DIR/far: the residual
# three times the noise and more, the normal off (median above 1 degree).
taken_for_distant() {
    run_ok "fit with $3" "$SVBRDF" fit "$1" --set "$3" --out "$2/far"
    awk -v r="$(median_residual)" 'BEGIN { printf "distant: median relative residual %s\n", r; exit !(r >= 0.015) }' &&
        pass "$4 taken for distant, the residual is 3x the noise and more" || fail "residual with $4 taken for distant"
    "$TOOLS/mapstat" normal "$2/far/normal.exr" "$2/truth/normal.exr" --median-max 1
    [ $? -eq 1 ] && pass "$4 taken for distant, the normal is off (median above 1 degree)" ||
        fail "$4 taken for distant should tilt the normal"
}

# pieces_hold CONFIG DIR WHAT: CONFIG fitted in 7-row bands and in
# launches of 14 steps that go on from a saved state (as on llvmpipe) into
# DIR/t7 and DIR/budget gives DIR/maps byte for byte: each lane's place,
# which near lights and a near camera depend on, is the pixel's.
pieces_hold() {
    run_ok "fit in 7-row bands" "$SVBRDF" fit --quiet "$1" --tile 7 --out "$2/t7"
    same_maps "$2/maps" "$2/t7" "$3, 7-row bands against one band"
    run_ok "fit in launches of 14 steps" "$SVBRDF" fit --quiet "$1" --set fit.step_budget=14 --out "$2/budget"
    same_maps "$2/maps" "$2/budget" "$3, launches of 14 steps against one launch"
}

# one_ring_near SYNTH_JSON DIR OFF WHAT: a one-ring capture synthesised into
# DIR, fitted to phi_a's and the normal's one-ring bounds; fitted with
# --set OFF (the near geometry taken away), the normal beyond its bound.
one_ring_near() {
    run_ok "synth, one ring, $4" "$SVBRDF" synth --quiet "$1"
    run_ok "fit, one ring, $4" "$SVBRDF" fit --quiet "$2/fit.json"
    one_ring_bounds "$2/maps" "$2/truth" && pass "one ring, $4: phi_a and the normal at the one-ring bounds" ||
        fail "one ring, $4"
    run_ok "fit, one ring, with $3" "$SVBRDF" fit --quiet "$2/fit.json" --set "$3" --out "$2/far"
    "$TOOLS/mapstat" normal "$2/far/normal.exr" "$2/truth/normal.exr" --median-max 0.5
    [ $? -eq 1 ] && pass "one ring with $3: the normal beyond the bound" ||
        fail "one ring with $3 should miss the normal's bound"
}

# render_psnr MAPS CONFIG OUT [ARG]...: `svbrdf render MAPS --capture
# CONFIG ARG... --out OUT`; prints its overall PSNR (nothing if it failed).
render_psnr() {
    maps=$1 config=$2 out=$3
    shift 3
    "$SVBRDF" render "$maps" --capture "$config" "$@" --out "$out" >"$work/render_out.txt" 2>"$work/render_err.txt"
    sed -n 's/.*images: PSNR \([0-9.]*\) dB overall.*/\1/p' "$work/render_out.txt"
}

# corner_rendered CONFIG DIR OFF WHAT: a 24 x 20 region of interest at the
# top right of CONFIG's 64-pixel-wide images fitted into DIR/corner and
# re-rendered as CONFIG says (at least 50 dB) and with --set OFF, which
# takes the near geometry away (6 dB below that and more).
corner_rendered() {
    roi='roi={"x": 40, "y": 0, "width": 24, "height": 20}'
    run_ok "fit a corner" "$SVBRDF" fit --quiet "$1" --set "$roi" --out "$2/corner"
    own=$(render_psnr "$2/corner" "$1" "$2/corner-r" --set "$roi")
    off=$(render_psnr "$2/corner" "$1" "$2/corner-off" --set "$roi" --set "$3")
    awk -v p="${own:-0}" -v f="${off:-99}" -v what="$3" 'BEGIN {
        printf "corner re-rendered: PSNR %s dB, %s dB with %s\n", p, f, what; exit !(p >= 50 && f < p - 6) }' &&
        pass "a region of interest in a corner: fitted and re-rendered at $4" || fail "the corner's $4"
}

median_residual() {
    sed -n 's/.*median relative residual \([0-9.e-]*\);.*/\1/p' "$work/err.txt"
}

# light_scales SYNTH_JSON MAPS_JSON LIMIT: the light scales maps.json lists
# against the synth configuration's light_scale, relative to their mean:
# exit 0 if every one is within LIMIT, 1 if not, 2 if they cannot be read.
light_scales() {
    python3 - "$1" "$2" "$3" <<'PY'
import json, sys
try:
    truth = json.load(open(sys.argv[1]))["light_scale"]
    got = json.load(open(sys.argv[2]))["model"]["light_scale"]
    assert len(got) == len(truth), "%d scales, %d images" % (len(got), len(truth))
except Exception as e:   # not a measurement: neither within nor beyond
    print("%s: %s" % (sys.argv[2], e))
    sys.exit(2)
mean = sum(truth) / len(truth)
worst = max(abs(g / (t / mean) - 1) for g, t in zip(got, truth))
print("%s: %d light scales, worst relative error %.5f" % (sys.argv[2], len(got), worst))
sys.exit(0 if worst <= float(sys.argv[3]) else 1)
PY
}

finish() {
    if [ "$failures" -gt 0 ]; then
        echo "$name: $failures check(s) failed"
        exit 1
    fi
    echo "$name: all checks passed"
    exit 0
}
