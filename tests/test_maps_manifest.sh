#!/bin/sh
# maps.json says exactly what each output file holds (tests/maps_check.c):
# for the fitted maps and for the ground truth, gray and RGB, every
# distribution; the exppow run also writes p. Each names the engine's
# version (software), as svbrdf --version does.
. "$SRCDIR/tests/lib.sh"

for d in ggx exppow; do
    cat >s_$d.json <<JSON
{"scene": "disc", "width": 48, "height": 40, "distribution": "$d", "p": 1.3,
 "noise": {"relative": 0.01}, "rings": [{"theta_i": 45, "n": 16}], "output": {"folder": "c_$d"}}
JSON
    run_ok "synth $d" "$SVBRDF" synth --quiet s_$d.json
    run_ok "fit $d" "$SVBRDF" fit --quiet c_$d/fit.json
    "$TOOLS/maps_check" c_$d/maps && pass "$d fitted maps" || fail "$d fitted maps"
    "$TOOLS/maps_check" c_$d/truth && pass "$d truth maps" || fail "$d truth maps"
done
# A fit's maps.json sums the run up (docs/maps.md, "summary"): its pixels,
# the pixels each flag marks, counted here from flags.png's 16-bit words
# (tests/image_rows), and the median relative residual the fit's closing
# line gives; the ground truth has no summary
run_ok "fit ggx again, with its summary" "$SVBRDF" fit c_ggx/fit.json --out c_ggx/sum
"$TOOLS/image_rows" c_ggx/sum/flags.png >flags_rows.txt || fail "image_rows flags.png"
median=$(sed -n 's/^fit: median relative residual \([0-9.e+-]*\);.*/\1/p' err.txt)
/usr/bin/python3 - c_ggx/sum/maps.json flags_rows.txt "$median" <<'PY' && pass "summary: pixels, every flag's count and the median residual agree" || fail "summary"
import json, sys
m = json.load(open(sys.argv[1]))
rows = open(sys.argv[2]).read().split("\n")
w, h = map(int, rows[0].split()[:2])
words = [int(v) for r in rows[1:h + 1] for v in r.split("|")[0].split()]
s = m["summary"]
ok = s["pixels"] == w * h == len(words)
for name, f in m["flags"].items():
    want = sum(1 for v in words if v & f["bit"])
    print(name, s["flagged"][name], want)
    ok &= s["flagged"][name] == want
print("median", s["median_residual"], sys.argv[3])
ok &= s["median_residual"] == float(sys.argv[3]) and sum(s["flagged"].values()) > 0
sys.exit(0 if ok else 1)
PY
grep -q '"summary"' c_ggx/truth/maps.json && fail "the truth's maps.json has a summary" || pass "no summary for the ground truth"
grep -q '"name":	"p"' c_exppow/maps/maps.json && pass "exppow lists p" || fail "exppow lists p"
grep -q '"name":	"p"' c_ggx/maps/maps.json && fail "ggx lists p" || pass "ggx has no p"
cat >gray.json <<'JSON'
{"scene": "stripes", "width": 24, "height": 16, "channels": 1, "rings": [{"theta_i": 45, "n": 12}],
 "output": {"folder": "g"}}
JSON
run_ok "synth gray" "$SVBRDF" synth --quiet gray.json
run_ok "fit gray" "$SVBRDF" fit --quiet g/fit.json
"$TOOLS/maps_check" g/maps && pass "gray fitted maps" || fail "gray fitted maps"
for f in kd ks alpha_x alpha_y phi_a normal anisotropy specularity residual flags \
    sigma_phi_a sigma_alpha_x sigma_alpha_y sigma_ks sigma_kd sigma_normal sigma_relight; do
    [ -f g/maps/$f.exr ] || fail "missing $f.exr"
done
[ -f g/maps/direction.png ] || fail "missing direction.png"
run_ok "fit gray, estimate only" "$SVBRDF" fit --quiet --estimate-only --out ge g/fit.json
"$TOOLS/maps_check" ge && pass "estimate-only maps" || fail "estimate-only maps"
[ -f ge/sigma_alpha_x.exr ] && fail "estimate-only run wrote standard errors" || pass "no standard errors without a fit"
grep -q '"stage":	"fourier-estimate"' ge/maps.json && pass "estimate-only stage" || fail "estimate-only stage"
/usr/bin/python3 -c "import json,sys; m=json.load(open('g/maps/maps.json')); sys.exit(0 if m['format']=='svbrdf-maps' and m['stage']=='fit' else 1)" &&
    pass "maps.json parses as JSON with format and stage" || fail "maps.json"
# the engine named as its --version names itself, in the fit's maps and the truth's
"$SVBRDF" --version | head -1 >version.txt
for m in g/maps g/truth ge; do
    /usr/bin/python3 -c "import json,sys; sys.exit(json.load(open('$m/maps.json')).get('software') != open('version.txt').read().strip())" &&
        pass "$m/maps.json names the software as svbrdf --version: $(cat version.txt)" || fail "$m/maps.json software"
done
finish
