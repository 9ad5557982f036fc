# svbrdf: one non-recursive Makefile for the tool, its kernels, tests and docs.
ACLOCAL_AMFLAGS = -I m4

AM_CFLAGS = -std=gnu11 -Wall -Wextra -Wno-unused-parameter -Wno-format-truncation $(SANITIZE_CFLAGS)
AM_CPPFLAGS = -include $(top_builddir)/config.h \
	-DSVBRDF_BUILD_DIR='"$(abs_top_builddir)"' \
	-DSVBRDF_SOURCE_KERNEL_DIR='"$(abs_top_srcdir)/kernels"' \
	-DSVBRDF_KERNEL_DIR='"$(pkgdatadir)/kernels"' \
	$(OPENCL_CFLAGS) $(PNG_CFLAGS) $(CJSON_CFLAGS) $(OPENEXR_CFLAGS) $(OPENCV_CFLAGS) $(TIFF_CFLAGS) $(MPI_CFLAGS)
AM_CXXFLAGS = -Wall -Wextra $(SANITIZE_CFLAGS)
AM_LDFLAGS = $(SANITIZE_LDFLAGS)
# make distcheck (the README's test command, so CI) builds with the
# sanitizers and runs the whole test suite under them
AM_DISTCHECK_CONFIGURE_FLAGS = --enable-sanitizers

# ---- the engine, as a library the tool and the tests link ------------------
noinst_LTLIBRARIES = libsvbrdf.la
libsvbrdf_la_SOURCES = \
	src/msg.c src/msg.h \
	src/jsonv.c src/jsonv.h src/spell.c src/spell.h \
	src/config.c src/config.h src/configparts.c src/configparts.h src/imagelist.c src/synthconfig.c \
	src/cfgset.c src/cfgset.h \
	src/clrt.c src/clrt.h \
	src/pngio.c src/pngio.h \
	src/ppmio.c src/ppmio.h \
	src/exrio.c src/exrio.h \
	src/imgread.c src/imgread.h src/imgsize.h src/tiffhead.c src/tiffhead.h src/exif.c src/exif.h \
	src/pageref.c src/pageref.h src/inputglob.c src/inputglob.h src/rig.c src/rig.h \
	src/geometry.c src/geometry.h \
	src/capture.c src/capture.h src/clipcheck.c src/clipcheck.h src/cliphint.c src/cliphint.h src/brackethint.c src/brackethint.h src/inspect.c src/inspect.h \
	src/warpread.c \
	src/prefetch.c src/prefetch.h src/postwrite.c src/postwrite.h src/progress.c src/progress.h src/bgtask.c src/bgtask.h src/clock.h \
	src/calibrate.c src/calibrate.h \
	src/flatfield.c src/flatfield.h \
	src/nearlight.c src/nearlight.h \
	src/reduce.c src/reduce.h \
	src/align.c src/align.h \
	src/alignlight.c src/alignlight.h \
	src/warpload.c src/warpload.h \
	src/outliers.c src/outliers.h \
	src/synthkernel.c src/synthkernel.h \
	src/mapsread.c src/mapsread.h \
	src/render.c src/render.h src/srgb.h \
	src/export.c src/export.h \
	src/fitdev.c src/fitdev.h \
	src/fitshare.c src/fitshare.h \
	src/mpisplit.c src/mpisplit.h \
	src/report.c src/report.h \
	src/compare.c src/compare.h \
	src/fsutil.c src/fsutil.h src/hash.h \
	src/maps.c src/maps.h \
	src/checkpoint.c src/checkpoint.h \
	src/interrupt.c src/interrupt.h \
	src/outlock.c src/outlock.h \
	src/scenes.c src/scenes.h \
	src/synth.c src/fit.c src/fitcheck.c src/fitcheck.h src/fitsummary.c src/fitsummary.h src/pipeline.h
if HAVE_OPENCV
libsvbrdf_la_SOURCES += src/cvio.cpp src/ecc.cpp
endif
if HAVE_LIBTIFF
libsvbrdf_la_SOURCES += src/tiffread.c src/tiffread.h src/tiffview.c src/tiffview.h
endif
libsvbrdf_la_LIBADD = $(OPENCL_LIBS) $(PNG_LIBS) $(CJSON_LIBS) $(OPENEXR_LIBS) $(OPENCV_LIBS) $(TIFF_LIBS) $(MPI_LIBS) -lm

bin_PROGRAMS = src/svbrdf
src_svbrdf_SOURCES = src/main.c src/cli.c src/cli.h src/cmd_run.c src/cmd_maps.c src/cmd_rig.c src/cmd_devices.c
src_svbrdf_LDADD = libsvbrdf.la
# OpenCV is C++: link with the C++ driver (automake's documented idiom)
nodist_EXTRA_src_svbrdf_SOURCES = src/cxx-link.cxx

# ---- kernels: installed under $(pkgdatadir)/kernels --------------------------
kernelsdir = $(pkgdatadir)/kernels
dist_kernels_DATA = \
	kernels/sv_port.h kernels/params.h kernels/flags.h kernels/model.h \
	kernels/rng.h kernels/capture.h kernels/dual.h kernels/model_dual.h kernels/linfit.h kernels/lanes.h \
	kernels/lm_costs.h kernels/lm_normal.h kernels/lm_solve.h kernels/lm_starts.h kernels/lm_finish.h \
	kernels/dft.cl kernels/estimate.cl kernels/synth.cl kernels/lm.cl kernels/render.cl

# ---- report and viewer templates: under $(pkgdatadir)/html, beside kernels/ -
svhtmldir = $(pkgdatadir)/html
dist_svhtml_DATA = html/report.html html/viewer.html

configsdir = $(pkgdatadir)/configs
dist_configs_DATA = configs/demo.json configs/demo-synth.json configs/two-rings-synth.json configs/my-rig.json

EXTRA_DIST = README.md bootstrap docs demo scripts bench .ci/run

# ---- documentation: the manual page and the docs, installed ------------------
# svbrdf.1 is written from docs/svbrdf.1.in with the installed folders named
# (make, not configure, so that they are the ones make install uses)
man_MANS = svbrdf.1
svbrdf.1: $(srcdir)/docs/svbrdf.1.in Makefile
	$(AM_V_GEN)sed -e '/^\.\\"/d' -e 's|@VERSION[@]|$(VERSION)|g' -e 's|@pkgdatadir[@]|$(pkgdatadir)|g' -e 's|@docdir[@]|$(docdir)|g' \
		-e 's|@datadir[@]|$(datadir)|g' \
		$(srcdir)/docs/svbrdf.1.in >$@.tmp && mv $@.tmp $@
CLEANFILES = svbrdf.1
# bash completion, where bash-completion looks for it under the prefix
bashcompletiondir = $(datadir)/bash-completion/completions
dist_bashcompletion_DATA = scripts/bash-completion/svbrdf
dist_doc_DATA = README.md docs/architecture.md docs/capture.md docs/compare.md docs/config.md \
	docs/export.md docs/fit.md docs/inputs.md docs/maps.md docs/model.md docs/reliability.md \
	docs/render.md docs/report.md docs/synth.md

include tests/Makefile.inc

# ---- fuzzing (libFuzzer, clang): make fuzz [FUZZ_SECONDS=60] ---------------
# Each target is built apart from the tool, with clang's libFuzzer, ASan and
# UBSan, from the seed corpus in fuzz/corpus/<target> (new inputs found go
# to fuzz/work/<target>, crashes to fuzz/work/crash-*).
FUZZ_CC = clang
FUZZ_FLAGS = -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
FUZZ_SECONDS = 60
FUZZ_TARGETS = config png ppm exr tiff exif
FUZZ_CPPFLAGS = $(AM_CPPFLAGS) $(CPPFLAGS) -std=gnu11
fuzz_config_SRC = src/config.c src/configparts.c src/imagelist.c src/synthconfig.c src/cfgset.c src/jsonv.c src/spell.c src/msg.c src/tiffhead.c src/pageref.c src/inputglob.c src/nearlight.c
fuzz_png_SRC = src/pngio.c src/fsutil.c src/spell.c src/msg.c
fuzz_ppm_SRC = src/ppmio.c src/msg.c
fuzz_exr_SRC = src/exrio.c src/fsutil.c src/spell.c src/msg.c
fuzz_tiff_SRC = src/tiffhead.c src/tiffread.c src/tiffview.c src/msg.c
fuzz_exif_SRC = src/exif.c src/tiffhead.c src/pageref.c src/msg.c
fuzz_LIBS = $(CJSON_LIBS) $(PNG_LIBS) $(OPENEXR_LIBS) $(OPENCL_LIBS) -lm
EXTRA_DIST += fuzz/fuzz_common.h fuzz/fuzz_config.c fuzz/fuzz_png.c fuzz/fuzz_ppm.c fuzz/fuzz_exr.c fuzz/fuzz_tiff.c fuzz/fuzz_exif.c \
	fuzz/corpus fuzz/README.md

fuzz/fuzz_config: $(srcdir)/fuzz/fuzz_config.c $(srcdir)/fuzz/fuzz_common.h config.h $(fuzz_config_SRC:%=$(srcdir)/%)
	@mkdir -p fuzz
	$(AM_V_CC)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_CPPFLAGS) -o $@ $(srcdir)/fuzz/fuzz_config.c \
		$(fuzz_config_SRC:%=$(srcdir)/%) $(fuzz_LIBS)
fuzz/fuzz_png: $(srcdir)/fuzz/fuzz_png.c $(srcdir)/fuzz/fuzz_common.h config.h $(fuzz_png_SRC:%=$(srcdir)/%)
	@mkdir -p fuzz
	$(AM_V_CC)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_CPPFLAGS) -o $@ $(srcdir)/fuzz/fuzz_png.c \
		$(fuzz_png_SRC:%=$(srcdir)/%) $(fuzz_LIBS)
fuzz/fuzz_ppm: $(srcdir)/fuzz/fuzz_ppm.c $(srcdir)/fuzz/fuzz_common.h config.h $(fuzz_ppm_SRC:%=$(srcdir)/%)
	@mkdir -p fuzz
	$(AM_V_CC)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_CPPFLAGS) -o $@ $(srcdir)/fuzz/fuzz_ppm.c \
		$(fuzz_ppm_SRC:%=$(srcdir)/%) $(fuzz_LIBS)
fuzz/fuzz_exr: $(srcdir)/fuzz/fuzz_exr.c $(srcdir)/fuzz/fuzz_common.h config.h $(fuzz_exr_SRC:%=$(srcdir)/%)
	@mkdir -p fuzz
	$(AM_V_CC)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_CPPFLAGS) -o $@ $(srcdir)/fuzz/fuzz_exr.c \
		$(fuzz_exr_SRC:%=$(srcdir)/%) $(fuzz_LIBS)

fuzz/fuzz_tiff: $(srcdir)/fuzz/fuzz_tiff.c $(srcdir)/fuzz/fuzz_common.h config.h $(fuzz_tiff_SRC:%=$(srcdir)/%)
	@mkdir -p fuzz
	$(AM_V_CC)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_CPPFLAGS) -o $@ $(srcdir)/fuzz/fuzz_tiff.c \
		$(fuzz_tiff_SRC:%=$(srcdir)/%) $(TIFF_LIBS)

fuzz/fuzz_exif: $(srcdir)/fuzz/fuzz_exif.c $(srcdir)/fuzz/fuzz_common.h config.h $(fuzz_exif_SRC:%=$(srcdir)/%)
	@mkdir -p fuzz
	$(AM_V_CC)$(FUZZ_CC) $(FUZZ_FLAGS) $(FUZZ_CPPFLAGS) -o $@ $(srcdir)/fuzz/fuzz_exif.c \
		$(fuzz_exif_SRC:%=$(srcdir)/%) -lm

fuzz: fuzz/fuzz_config fuzz/fuzz_png fuzz/fuzz_ppm fuzz/fuzz_exr fuzz/fuzz_tiff fuzz/fuzz_exif
	@set -e; for t in $(FUZZ_TARGETS); do \
		mkdir -p fuzz/work/$$t; \
		echo "fuzz: $$t for $(FUZZ_SECONDS) s"; \
		ASAN_OPTIONS=allocator_may_return_null=1 ./fuzz/fuzz_$$t -max_total_time=$(FUZZ_SECONDS) \
			-print_final_stats=1 -artifact_prefix=fuzz/work/ -rss_limit_mb=2048 \
			fuzz/work/$$t $(srcdir)/fuzz/corpus/$$t 2>fuzz/work/$$t.log || \
			{ tail -40 fuzz/work/$$t.log; exit 1; }; \
		grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|cov: " fuzz/work/$$t.log | tail -3; \
	done
.PHONY: fuzz
