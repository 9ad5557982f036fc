# lib.sh: helpers for the shell tests.  Each test works in its own folder
# under $WORKDIR (the build tree), never in the source tree.
set -u
name=$(basename "$0" .sh)
work="$WORKDIR/$name"
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 99
failures=0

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

finish() {
    if [ "$failures" -gt 0 ]; then
        echo "$name: $failures check(s) failed"
        exit 1
    fi
    echo "$name: all checks passed"
    exit 0
}
