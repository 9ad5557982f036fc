#!/bin/sh
# installcheck.sh BINDIR PKGDATADIR MANDIR DOCDIR DATADIR (make installcheck, which
# make distcheck runs on its own installation): the installed tool, run from
# BINDIR, away from its build tree, reads the installed kernels and report
# templates, renders a noise-free capture and fits it to the capture's own
# signal, and the manual page, bash completion, configurations and
# documentation are where they belong, as the source has them.
. "$SRCDIR/tests/lib.sh"

bindir=$1 pkgdatadir=$2 mandir=$3 docdir=$4 datadir=$5
SVBRDF_BIN="$bindir/svbrdf"
SVBRDF="$SRCDIR/tests/svbrdf-checked"
export SVBRDF_BIN
unset SVBRDF_KERNEL_DIR SVBRDF_HTML_DIR

# the installed binary reads the installed kernels, not the source tree's
if "$SVBRDF" --version >ver.txt 2>&1 && grep -qx "kernels: $pkgdatadir/kernels" ver.txt; then
    pass "the installed svbrdf reads $pkgdatadir/kernels"
else
    fail "the installed svbrdf's kernel folder: $(grep kernels ver.txt)"
fi

# same_files WHAT FROM_DIR TO_DIR FILE...: each FILE installed, alike
same_files() {
    what=$1 from=$2 to=$3
    shift 3
    bad=
    for f in "$@"; do
        cmp -s "$from/$f" "$to/$f" || bad="$bad $f"
    done
    [ -z "$bad" ] && pass "$what: $# file(s) installed as the source has them" ||
        fail "$what: not installed, or not alike:$bad"
}
same_files kernels "$SRCDIR/kernels" "$pkgdatadir/kernels" $(cd "$SRCDIR/kernels" && ls)
same_files "report templates" "$SRCDIR/html" "$pkgdatadir/html" $(cd "$SRCDIR/html" && ls)
same_files configs "$SRCDIR/configs" "$pkgdatadir/configs" $(cd "$SRCDIR/configs" && ls)
same_files docs "$SRCDIR/docs" "$docdir" $(cd "$SRCDIR/docs" && ls *.md)
same_files README "$SRCDIR" "$docdir" README.md
same_files "bash completion" "$SRCDIR/scripts/bash-completion" "$datadir/bash-completion/completions" svbrdf

# the installed kernels at work: a noise-free capture rendered and fitted
cat >s.json <<'JSON'
{"scene": "population", "width": 24, "height": 16, "seed": 5,
 "rings": [{"theta_i": 30, "n": 8}, {"theta_i": 60, "n": 8}], "distribution": "ggx",
 "population": {"tilt_max": 10}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth with the installed kernels" "$SVBRDF" synth --quiet s.json
run_ok "fit with the installed kernels" "$SVBRDF" fit --quiet c/fit.json
"$TOOLS/relight_check" c/maps c/truth --rings c/fit.json --frac-within 1e-3 0.99 &&
    pass "the installed tool's fit reproduces the capture" || fail "the installed tool's fit"
# the installed templates at work: the report's data filled in
run_ok "report with the installed templates" "$SVBRDF" report --quiet c/maps
if [ -s c/maps/report.html ] && [ -s c/maps/viewer.html ] &&
    ! grep -q '/\*@SVBRDF_DATA@\*/null' c/maps/report.html c/maps/viewer.html; then
    pass "report.html and viewer.html written from the installed templates, data filled in"
else
    fail "report from the installed templates"
fi

# the manual page, naming the folders this installation uses
man1="$mandir/man1/svbrdf.1"
if [ -f "$man1" ] && grep -qx "\.I $pkgdatadir/kernels/" "$man1" && grep -qx "\.I $docdir/" "$man1"; then
    pass "svbrdf.1 installed in $mandir/man1, naming $pkgdatadir and $docdir"
else
    fail "svbrdf.1 not installed in $mandir/man1, or naming other folders"
fi
if command -v man >/dev/null 2>&1; then
    MANWIDTH=80 man -l "$man1" >man.txt 2>man.err
    grep -q "^NAME" man.txt && grep -q "svbrdf  *-  *anisotropic  *reflectance" man.txt &&
        pass "man -l shows the page" || fail "man -l: $(head -2 man.err)"
fi
finish
