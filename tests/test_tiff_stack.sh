#!/bin/sh
# A capture saved as one multi-page TIFF (a stack, as ImageJ/Fiji and many
# capture rigs write one; docs/inputs.md, "TIFF stacks"): {"stack": FILE}
# reads its pages as the photographs, ring by ring, and fits to maps
# byte-identical to those of the PNG originals (little- or big-endian,
# classic or BigTIFF), with thumbnails chained between the pages skipped (a reader that counted them would read a
# thumbnail as inputs[1]), "first" choosing where the capture begins (a
# reader that ignored it would take two stray pages), each page's own EXIF
# directory read for "exposure": "exif" (a reader that took the first
# page's for every page would see no change of ISO), and the same pages
# named one by one as FILE[page=N], also from two stacks in turn (and a
# file whose name holds "[page=" before its end read as a file). Refused, before any work: a stack with
# fewer pages than the rings; a page of a file that is no TIFF; a malformed
# page; an object with both a pattern and a stack. One multi-page file
# given as a list is refused with the hint to write it as a stack. Pages
# after the first need libtiff: skipped in a build without it.
. "$SRCDIR/tests/lib.sh"

if ! "$SVBRDF" --version | grep -q "TIFF streamed (libtiff)"; then
    echo "SKIP: built without libtiff"
    exit 77
fi
mt="$SRCDIR/tests/make_tiff.py"

cat >cap.json <<'JSON'
{"scene": "stripes", "width": 24, "height": 16, "channels": 3, "bit_depth": 16,
 "noise": {"relative": 0.01}, "rings": [{"theta_i": 30, "n": 6}, {"theta_i": 60, "n": 6, "phi0": 30}],
 "output": {"folder": "cap"}}
JSON
run_ok "synth a two-ring capture" "$SVBRDF" synth --quiet cap.json
run_ok "fit it (PNG)" "$SVBRDF" fit --quiet cap/fit.json
pngs=$(ls cap/capture_*.png)

# fit_stack NAME INPUTS [EXTRA]: cap/fit_NAME.json, synth's fit.json with
# "inputs" replaced by INPUTS (JSON) and EXTRA keys added, maps in cap/maps_NAME
fit_stack() {
    python3 - cap/fit.json "cap/fit_$1.json" "$2" "$1" "${3:-}" <<'PY' || fail "write cap/fit_$1.json"
import json, sys
cfg = json.load(open(sys.argv[1]))
cfg["inputs"] = json.loads(sys.argv[3])
cfg["output"]["folder"] = "maps_" + sys.argv[4]
if sys.argv[5]:
    cfg.update(json.loads(sys.argv[5]))
json.dump(cfg, open(sys.argv[2], "w"), indent=1)
PY
}

# the twelve pages, a thumbnail after each
python3 "$mt" stack cap/stack.tif $pngs --thumbnails || fail "make_tiff stack"
fit_stack stack '{"stack": "stack.tif"}'
"$SVBRDF" fit --quiet cap/fit_stack.json 2>stack_err.txt || fail "fit the stack: $(cat stack_err.txt)"
same_maps cap/maps cap/maps_stack "a 12-page stack with thumbnails between the pages"
[ ! -s stack_err.txt ] && pass "a stack of as many pages as the rings: no warning" ||
    fail "a stack of as many pages as the rings: $(cat stack_err.txt)"

# the other byte order, and BigTIFF (8-byte offsets): each page opened at
# its directory, the header's first-directory offset read as the page's
python3 "$mt" stack cap/stack_mm.tif $pngs --thumbnails --big-endian || fail "make_tiff stack --big-endian"
fit_stack mm '{"stack": "stack_mm.tif"}'
run_ok "fit a big-endian stack" "$SVBRDF" fit --quiet cap/fit_mm.json
same_maps cap/maps cap/maps_mm "a big-endian (MM) stack with thumbnails"
python3 "$mt" stack cap/stack_big.tif $pngs --thumbnails-before --bigtiff --big-endian || fail "make_tiff stack --bigtiff"
fit_stack big '{"stack": "stack_big.tif"}'
run_ok "fit a BigTIFF stack" "$SVBRDF" fit --quiet cap/fit_big.json
same_maps cap/maps cap/maps_big "a big-endian BigTIFF stack, a thumbnail before each page"

# two stray pages before the capture: "first": 2 skips them; without it
# the fit is warned that the stack holds more pages than it takes
python3 "$mt" stack cap/stack14.tif cap/capture_05.png cap/capture_09.png $pngs || fail "make_tiff stack14"
fit_stack first '{"stack": "stack14.tif", "first": 2}'
run_ok "fit pages 2-13 of a 14-page stack" "$SVBRDF" fit --quiet cap/fit_first.json
same_maps cap/maps cap/maps_first "pages 2-13 of a 14-page stack (first 2)"
fit_stack more '{"stack": "stack14.tif"}'
"$SVBRDF" fit --quiet cap/fit_more.json 2>more_err.txt || fail "fit the first 12 of 14 pages"
grep -qF "inputs.stack: 'cap/stack14.tif' holds 14 pages, and the rings take the first 12 (inputs.count and inputs.first choose others)" more_err.txt &&
    pass "a stack of more pages than the rings take is warned of" || fail "14-page stack: $(cat more_err.txt)"

# the same pages named one by one
list=$(i=0; sep=; while [ $i -lt 12 ]; do printf '%s"stack.tif[page=%d]"' "$sep" $i; sep=', '; i=$((i + 1)); done)
fit_stack named "[$list]"
run_ok "fit the pages named FILE[page=N]" "$SVBRDF" fit --quiet cap/fit_named.json
same_maps cap/maps cap/maps_named "the pages named one by one as stack.tif[page=N]"

# pages of two stacks of the same size, in turn: the even photographs in
# one, a thumbnail after each, the odd in the other, a thumbnail before
# each (the directories of the last file read are kept, known by its
# inode, size and times: a reader that took one stack's chain for the
# other's would open thumbnails as pages)
python3 "$mt" stack cap/even.tif $(ls cap/capture_*.png | sed -n 'p;n') --thumbnails || fail "make_tiff even"
python3 "$mt" stack cap/odd.tif $(ls cap/capture_*.png | sed -n 'n;p') --thumbnails-before || fail "make_tiff odd"
[ "$(wc -c <cap/even.tif)" -eq "$(wc -c <cap/odd.tif)" ] || fail "the two stacks differ in size"
turns=$(i=0; sep=; while [ $i -lt 6 ]; do printf '%s"even.tif[page=%d]", "odd.tif[page=%d]"' "$sep" $i $i; sep=', '; i=$((i + 1)); done)
fit_stack turns "[$turns]"
run_ok "fit pages of two stacks in turn" "$SVBRDF" fit --quiet cap/fit_turns.json
same_maps cap/maps cap/maps_turns "pages of two stacks of the same size, read in turn"

# "[page=" inside a name, not ending it, is part of the name
cp cap/capture_00.png "cap/odd[page=1].png"
fit_stack odd "[\"odd[page=1].png\", $(echo "$list" | cut -d, -f2-)]"
run_ok "fit with a file named odd[page=1].png" "$SVBRDF" fit --quiet cap/fit_odd.json
same_maps cap/maps cap/maps_odd "a file whose name holds [page= before its end, read as a file"

# every page its own EXIF directory: page 2 at ISO 200, the others 100
python3 "$mt" stack cap/stack_exif.tif $pngs --iso 100,100,200,100,100,100,100,100,100,100,100,100 ||
    fail "make_tiff stack --iso"
fit_stack exif '{"stack": "stack_exif.tif"}' '{"exposure": "exif"}'
fit_stack exif_num '{"stack": "stack_exif.tif"}' '{"exposure": [1, 1, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1]}'
run_ok "fit a stack, exposure exif" "$SVBRDF" fit --quiet cap/fit_exif.json
run_ok "fit a stack, exposure as numbers" "$SVBRDF" fit --quiet cap/fit_exif_num.json
same_maps cap/maps_exif cap/maps_exif_num "a stack's EXIF exposure, page by page (ISO 200 on page 2)"
cmp -s cap/maps_exif/kd.exr cap/maps/kd.exr && fail "exposure exif on the stack changed nothing: the pages' EXIF unread" ||
    pass "exposure exif on the stack scales page 2 (kd differs from the unscaled fit's)"

# refusals, before any output
python3 "$mt" stack cap/stack11.tif $(ls cap/capture_*.png | head -11) || fail "make_tiff stack11"
fit_stack short '{"stack": "stack11.tif"}'
expect_error "a stack of 11 pages for 12 images" cap/maps_short \
    "inputs[11]: 'cap/stack11.tif' holds 11 full-resolution images (pages 0 to 10): it has no page 11" \
    "$SVBRDF" fit --quiet cap/fit_short.json
fit_stack list1 '["stack.tif"]'
expect_error "one multi-page file as a list" cap/maps_list1 \
    "'cap/stack.tif' holds 12 pages: to read them as the photographs, write \"inputs\": {\"stack\": FILE}" \
    "$SVBRDF" fit --quiet cap/fit_list1.json
fit_stack notiff "[$(echo "$list" | sed 's|stack.tif\[page=3\]|capture_03.png[page=0]|')]"
expect_error "a page of a PNG" cap/maps_notiff \
    "inputs[3]: 'cap/capture_03.png[page=0]' names page 0 of 'cap/capture_03.png', which is no TIFF" \
    "$SVBRDF" fit --quiet cap/fit_notiff.json
fit_stack badpage "[$(echo "$list" | sed 's|stack.tif\[page=3\]|stack.tif[page=x]|')]"
expect_error "a malformed page" cap/maps_badpage \
    "a page is named as NAME[page=N], N a whole number from 0 to 1023" \
    "$SVBRDF" fit --quiet cap/fit_badpage.json
fit_stack both '{"stack": "stack.tif", "pattern": "capture_%02d.png", "count": 12}'
expect_error "a pattern and a stack" cap/maps_both "one of the three" "$SVBRDF" fit --quiet cap/fit_both.json
finish
