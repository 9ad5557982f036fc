#!/bin/sh
# A capture as an outside user makes one: rendered by tests/independent_capture.py
# (MODEL.md written again in plain Python, 16-bit PNGs of its own), fitted
# with a hand-written fit.json that sets no fit option (the defaults), and
# the maps read back through maps.json alone (by name and encoding, decoded
# by the manifest's lo and hi).  Six materials with axes and normals in
# every quadrant, one ring (GGX, sense -1, phi0 10 deg) and two rings
# (Beckmann; exppow with p = 0.8, an odd ring of 9): phi_a within 0.05 deg
# and the normal within 0.1 deg, and on two rings the roughnesses, ks and
# kd within 1%.  A fourth case is an 8-bit camera's (sRGB, a black level,
# highlights clipped at 255 and so masked; two rings of GGX), held to
# 8-bit quantisation's bounds: misread transfer, black level or mask fail it.
# A fifth writes RGBA PNGs, some samples transparent (alpha 0, colour 0):
# masked, not read as black.  A sixth holds five materials that the defaults once left in wrong basins
# (one ring of Beckmann; docs/fit.md "Starts", the grid's points of two
# more normals) to the one-ring bounds.  A seventh is lit by a lamp 2 image widths
# from a rig's axis that stands off the images' centre (light_distance,
# light_centre; docs/model.md "A near light"), each pixel rendered at its
# own directions and inverse square: two rings' bounds (the axis taken at
# the images' centre, or its y read upwards, misses them by 30-60 times).
# An eighth is seen by a camera 1.5 widths over the images' centre
# (camera_distance, docs/model.md "A near camera"), each pixel from its own
# view: two rings' bounds (taken for distant: the normal 7.6 degrees off);
# a ninth, one ring with both the lamp near (off the centre) and the camera,
# the one-ring bounds.  A convention read differently (a light's azimuth, the
# frame, the sense, a channel order), a manifest without its files
# (as it was until session 17) or defaults that leave a noise-free pixel
# in a wrong basin (fit.retry_correlation, docs/fit.md "Starts") fail it.
. "$SRCDIR/tests/lib.sh"

for c in ggx_one_ring beckmann_two_rings exppow_two_rings ggx_two_rings_srgb8 ggx_two_rings_rgba \
    beckmann_basins ggx_two_rings_near ggx_two_rings_camera ggx_one_ring_near_camera; do
    run_ok "render $c" python3 "$SRCDIR/tests/independent_capture.py" render $c $c
    run_ok "fit $c" "$SVBRDF" fit --quiet $c/fit.json
    if python3 "$SRCDIR/tests/independent_capture.py" check $c/maps $c/truth.json >chk.txt; then
        pass "$(cat chk.txt)"
    else
        fail "$(cat chk.txt)"
    fi
done
finish
