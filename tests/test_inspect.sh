#!/bin/sh
# svbrdf inspect (docs/inputs.md, "Inspecting a capture"): one pass over a
# capture's images as fit reads them. Its figures, read back from --json,
# are those of the photographs themselves (tests/pngread.py reads the codes
# with zlib alone, and linearises them by docs/inputs.md): per image the
# mean linear value of the samples below saturation_level (divided by the
# image's exposure), the fractions at or above saturation_level and at or
# below black_level, the largest code (and its light's ring and azimuth,
# as the rings give them), all of the region of interest's
# samples alone; levels and region set with --set on the same capture, so
# that the fractions are not all zero. A capture clipped below saturation_level
# has its clip listed (and warned of, as fit does); one whose first frame
# is dark gets its table, then fit's refusal and exit 1. Nothing written.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "population", "width": 40, "height": 24, "seed": 3, "rings": [{"theta_i": 45, "n": 12}],
 "noise": {"relative": 0.01}, "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
mkdir -p c/k c/d
python3 "$SRCDIR/tests/clip_pngs.py" c/capture_%02d.png 12 45000 c/k/capture_%02d.png >/dev/null || fail "clip"
cp c/capture_*.png c/d/ && python3 "$SRCDIR/tests/clip_pngs.py" c/capture_%02d.png 1 0 c/d/capture_%02d.png >/dev/null ||
    fail "dark frame"
for d in k d; do fit_json_for c $d png; done
# exposures: image 3 shot at twice the light
python3 - <<'PY' || fail "exposure configuration"
import json
cfg = json.load(open("c/fit.json"))
cfg["exposure"] = [2 if k == 3 else 1 for k in range(12)]
json.dump(cfg, open("c/fit_e.json", "w"))
PY
mkdir -p none
find c none -type f | sort >before.txt

run_ok "inspect, levels and a region set" "$SVBRDF" inspect --json c/fit_e.json --set black_level=3000 \
    --set saturation_level=50000 --set 'roi={"x": 5, "y": 3, "width": 20, "height": 15}' \
    --set 'rings[0].phi0=10' --set 'rings[0].sense=-1'
cp out.txt levels.json
python3 - levels.json <<'PY' >chk.txt && pass "inspect's figures are the photographs': $(cat chk.txt)" ||
import json, os, sys
sys.path.insert(0, os.path.join(os.environ["SRCDIR"], "tests"))
from pngread import read
got = json.load(open(sys.argv[1]))
black, sat, maxcode = 3000, 50000, 65535
worst, bad = 0.0, []
for k, item in enumerate(got["inputs"]):
    w, h, ch, bits, rows = read("c/capture_%02d.png" % k)
    codes = [v for r in rows[3:18] for v in r[5 * ch:25 * ch]]   # the region
    below = [v for v in codes if v < sat]
    mean = sum((v - black) / maxcode for v in below if v >= black) / len(below) / (2 if k == 3 else 1)
    want = {"mean": mean, "saturated": sum(v >= sat for v in codes) / len(codes),
            "dark": sum(v <= black for v in below) / len(codes), "max_code": max(codes),
            "transparent": 0.0, "exposure": 2 if k == 3 else 1,
            "ring": 0, "theta_i": 45, "phi": (10 - 30 * k) % 360}
    for key, v in want.items():
        err = abs(item[key] - v) / max(abs(v), 1e-12 if key != "phi" else 1)
        worst = max(worst, err)
        if err > 1e-5:
            bad.append(f"inputs[{k}].{key}: {item[key]} against {v}")
sat_any = sum(i["saturated"] > 0 for i in got["inputs"])
dark_any = sum(i["dark"] > 0 for i in got["inputs"])
print(f"12 images, worst relative difference {worst:.2g} (need 1e-5); {sat_any} with saturated samples, "
      f"{dark_any} with dark ones; clips {got['clips']}, refused {got['refused']}")
if got["region"] != {"x": 5, "y": 3, "width": 20, "height": 15} or got["rows_read"] != 15:
    bad.append(f"region {got['region']}, rows_read {got['rows_read']}")
ok = not bad and sat_any > 0 and dark_any > 0 and got["clips"] == [] and got["refused"] is None
sys.exit(0 if ok else "\n".join(bad) or "the levels left nothing saturated or dark")
PY
    fail "inspect's figures: $(cat chk.txt)"
grep -q "warning" err.txt && fail "warned on the clean capture: $(cat err.txt)" || pass "the clean capture: no warning"

run_ok "inspect the table" "$SVBRDF" inspect c/fit.json
[ "$(grep -c ' c/capture_[0-9]*\.png$' out.txt)" -eq 12 ] && grep -q "^inspect: mean (exposure applied" out.txt &&
    pass "the table: a row per image and the spread of the means" || fail "the table: $(cat out.txt)"

run_ok "inspect the clipped capture" "$SVBRDF" inspect --json c/fit_k.json
python3 -c '
import json, sys
clips = json.load(open("out.txt"))["clips"]
sys.exit(not ([c["channel"] for c in clips] == ["R", "G", "B"] and all(c["code"] == 45000 for c in clips)))' &&
    grep -qF '"saturation_level": 45000 masks them' err.txt &&
    pass "the clip listed in each channel, at 45000, and warned of" || fail "clipped: $(cat out.txt err.txt)"

"$SVBRDF" inspect c/fit_d.json >out.txt 2>err.txt
rc=$?
[ $rc -eq 1 ] && grep -q "^ *0 .* 100.00% .* c/d/capture_00.png$" out.txt &&
    grep -q "inputs\[0\]: 'c/d/capture_00.png': every sample is at or below the black level" err.txt &&
    pass "a dark frame: the table (image 0 100% dark), then fit's refusal, exit 1" ||
    fail "dark frame: exit $rc: $(cat out.txt err.txt)"

expect_error "an option of fit's" none "--device, --out and --tile are fit's" "$SVBRDF" inspect c/fit.json --out none
find c none -type f | sort >after.txt
cmp -s before.txt after.txt && pass "nothing written" || fail "inspect wrote files: $(diff before.txt after.txt)"
finish
