#!/bin/sh
# Memory follows memory_limit_mb, not the image: a 2048x256, N = 8 capture
# fitted (Fourier estimates) with a 200 MiB limit is cut into bands, its peak
# resident memory (getrusage, as `svbrdf fit` reports it) stays under the
# limit, it uses less than the same fit in one band, and the maps are
# identical.  (tests/test_memory_4096.sh runs 4096x4096; bench/huge.sh
# compares 8192^2 with 2048^2.)  Images decoded whole (OpenEXR here) stay in
# memory: the bands take what they leave (fewer rows than the PNG twin's at
# 300 MiB), and where they leave less than a quarter of the budget (200 MiB)
# the run says so. TIFF in strips is streamed through libtiff: its bands
# are the PNG twin's.
. "$SRCDIR/tests/lib.sh"

cat >s.json <<'JSON'
{"scene": "stripes", "width": 2048, "height": 256, "rings": [{"theta_i": 45, "n": 8}],
 "output": {"folder": "c", "formats": ["exr"]}}
JSON
run_ok "synth" "$SVBRDF" synth --quiet s.json
/usr/bin/python3 -c "
import json; c = json.load(open('c/fit.json'))
for name, mb in (('small', 200), ('big', 4096)):
    c['memory_limit_mb'] = mb; c['output'] = {'folder': name, 'formats': ['exr']}
    json.dump(c, open('c/%s.json' % name, 'w'))"
for run in small big; do
    "$SVBRDF" fit --estimate-only c/$run.json >/dev/null 2>$run.err || fail "fit $run"
    grep -E "row bands|peak memory" $run.err
done
rows_small=$(sed -n 's/.*, \([0-9]*\)-row bands.*/\1/p' small.err)
rows_big=$(sed -n 's/.*, \([0-9]*\)-row bands.*/\1/p' big.err)
mem_small=$(sed -n 's/^fit: peak memory \([0-9]*\) MiB.*/\1/p' small.err)
mem_big=$(sed -n 's/^fit: peak memory \([0-9]*\) MiB.*/\1/p' big.err)
[ -n "$rows_small" ] && [ "$rows_small" -lt 256 ] && pass "200 MiB: $rows_small-row bands" || fail "200 MiB should cut bands (got '$rows_small')"
[ "$rows_big" = 256 ] && pass "4096 MiB: one band" || fail "4096 MiB should take one band (got '$rows_big')"
if "$SVBRDF" --version | grep -q Sanitizer; then
    # ASan's shadow memory and quarantine are not the engine's: reported only
    echo "sanitizer build: peak $mem_small MiB not held to the 200 MiB limit"
else
    [ -n "$mem_small" ] && [ "$mem_small" -le 200 ] && pass "peak $mem_small MiB <= 200 MiB" ||
        fail "peak '$mem_small' MiB over the 200 MiB limit"
fi
[ -n "$mem_big" ] && [ "$mem_small" -lt "$mem_big" ] && pass "less memory than one band ($mem_big MiB)" || fail "memory does not follow the limit ($mem_small vs $mem_big)"
same=1
for f in c/small/*.exr; do cmp -s "$f" "c/big/$(basename "$f")" || same=0; done
ls c/small/*.exr >/dev/null 2>&1 || same=0
[ $same -eq 1 ] && pass "maps identical" || fail "maps depend on the band size"
# the same capture as OpenEXR, decoded whole: 48 MiB
cat >x.json <<'JSON'
{"scene": "stripes", "width": 2048, "height": 256, "rings": [{"theta_i": 45, "n": 8}], "bit_depth": 32,
 "output": {"folder": "x", "formats": ["exr"]}}
JSON
run_ok "synth as OpenEXR" "$SVBRDF" synth --quiet x.json
/usr/bin/python3 -c "
import json
for cap in ('c', 'x'):
    c = json.load(open(cap + '/fit.json'))
    for mb in (200, 300):
        c['memory_limit_mb'] = mb; c['output'] = {'folder': 'l%d' % mb, 'formats': ['exr']}
        json.dump(c, open('%s/l%d.json' % (cap, mb), 'w'))"
for cap in c x; do
    for mb in 200 300; do
        "$SVBRDF" fit --estimate-only $cap/l$mb.json >/dev/null 2>$cap$mb.err || fail "fit $cap at $mb MiB"
        grep -E "warning|row bands|peak memory" $cap$mb.err
    done
done
rows_png=$(sed -n 's/.*, \([0-9]*\)-row bands.*/\1/p' c300.err)
rows_exr=$(sed -n 's/.*, \([0-9]*\)-row bands.*/\1/p' x300.err)
[ -n "$rows_exr" ] && [ -n "$rows_png" ] && [ "$rows_exr" -lt "$rows_png" ] &&
    pass "300 MiB: OpenEXR $rows_exr-row bands, PNG $rows_png: the whole images counted" ||
    fail "300 MiB: OpenEXR '$rows_exr'-row bands, PNG '$rows_png'"
grep -q "decoded whole" x300.err c200.err c300.err && fail "warned where the limit holds" ||
    pass "no warning where the whole images leave room"
grep -q "warning: .*the input images decoded whole (OpenEXR, interlaced PNG, TIFF in one strip or formats OpenCV reads) take 48 MiB, and memory_limit_mb 200 leaves 40" x200.err &&
    pass "200 MiB: the whole images named, with their size" || fail "200 MiB: no warning"
# the PNG capture as uncompressed TIFF in strips (OpenCV writes strips of a
# few rows), read through libtiff a strip at a time: streamed, so its bands
# are the PNG twin's, where OpenCV's whole images would have taken 48 MiB
if [ -x "$TOOLS/cv_convert" ] && "$SVBRDF" --version | grep -q "TIFF streamed (libtiff)"; then
    mkdir -p c/tif
    for f in c/capture_*.png; do
        "$TOOLS/cv_convert" "$f" c/tif/$(basename "$f" .png).tif raw || fail "cv_convert $f"
    done
    sed 's|capture_%02d.png|tif/capture_%02d.tif|; s|"folder": *"l300"|"folder": "t300"|' c/l300.json >c/t300.json
    "$SVBRDF" fit --estimate-only c/t300.json >/dev/null 2>t300.err || fail "fit the TIFF twin at 300 MiB"
    grep -E "warning|row bands|peak memory" t300.err
    rows_tif=$(sed -n 's/.*, \([0-9]*\)-row bands.*/\1/p' t300.err)
    [ -n "$rows_tif" ] && [ "$rows_tif" = "$rows_png" ] &&
        pass "300 MiB: TIFF in strips $rows_tif-row bands, as the PNG twin's: streamed" ||
        fail "300 MiB: TIFF '$rows_tif'-row bands, PNG '$rows_png'"
    same=1
    for f in c/l300/*.exr; do cmp -s "$f" "c/t300/$(basename "$f")" || same=0; done
    [ $same -eq 1 ] && pass "TIFF twin: maps identical to the PNG's" || fail "TIFF twin: maps differ"
    # and its resident memory is the PNG twin's: libtiff maps the files it
    # reads unless told not to, and the mapped pages of every image (here
    # 8 of 3 MiB) would stay resident all run
    mem_png=$(sed -n 's/^fit: peak memory \([0-9]*\) MiB.*/\1/p' c300.err)
    mem_tif=$(sed -n 's/^fit: peak memory \([0-9]*\) MiB.*/\1/p' t300.err)
    if "$SVBRDF" --version | grep -q Sanitizer; then
        echo "sanitizer build: TIFF twin's peak $mem_tif MiB, PNG's $mem_png, not compared"
    else
        [ -n "$mem_tif" ] && [ -n "$mem_png" ] && [ "$mem_tif" -le $((mem_png + 6)) ] &&
            pass "TIFF twin: peak $mem_tif MiB, the PNG twin's $mem_png (+6 allowed)" ||
            fail "TIFF twin: peak '$mem_tif' MiB against the PNG twin's '$mem_png'"
    fi
fi
printf '%s\n' "$(sed 's/"memory_limit_mb": [0-9]*/"memory_limit_mb": 64/' c/small.json)" >c/tiny.json
expect_error "a limit too small for one row" tiny "memory_limit_mb: 64 MiB cannot hold one row" "$SVBRDF" fit --estimate-only --out tiny c/tiny.json
finish
