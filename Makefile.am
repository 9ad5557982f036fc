# svbrdf: one non-recursive Makefile for the tool, its kernels, tests and docs.
ACLOCAL_AMFLAGS = -I m4

AM_CFLAGS = -std=gnu11 -Wall -Wextra -Wno-unused-parameter -Wno-format-truncation $(SANITIZE_CFLAGS)
AM_CPPFLAGS = -include $(top_builddir)/config.h \
	-DSVBRDF_BUILD_DIR='"$(abs_top_builddir)"' \
	-DSVBRDF_SOURCE_KERNEL_DIR='"$(abs_top_srcdir)/kernels"' \
	-DSVBRDF_KERNEL_DIR='"$(pkgdatadir)/kernels"' \
	$(OPENCL_CFLAGS) $(PNG_CFLAGS) $(CJSON_CFLAGS) $(OPENEXR_CFLAGS) $(OPENCV_CFLAGS)
AM_CXXFLAGS = -Wall -Wextra $(SANITIZE_CFLAGS)
AM_LDFLAGS = $(SANITIZE_LDFLAGS)
# make distcheck (the README's test command, so CI) builds with the
# sanitizers and runs the whole test suite under them
AM_DISTCHECK_CONFIGURE_FLAGS = --enable-sanitizers

# ---- the engine, as a library the tool and the tests link ------------------
noinst_LTLIBRARIES = libsvbrdf.la
libsvbrdf_la_SOURCES = \
	src/msg.c src/msg.h \
	src/jsonv.c src/jsonv.h \
	src/config.c src/config.h \
	src/clrt.c src/clrt.h \
	src/pngio.c src/pngio.h \
	src/ppmio.c src/ppmio.h \
	src/exrio.c src/exrio.h \
	src/imgread.c src/imgread.h \
	src/geometry.c src/geometry.h \
	src/capture.c src/capture.h \
	src/fsutil.c src/fsutil.h src/hash.h \
	src/maps.c src/maps.h \
	src/checkpoint.c src/checkpoint.h \
	src/scenes.c src/scenes.h \
	src/synth.c src/fit.c src/pipeline.h
if HAVE_OPENCV
libsvbrdf_la_SOURCES += src/cvio.cpp
endif
libsvbrdf_la_LIBADD = $(OPENCL_LIBS) $(PNG_LIBS) $(CJSON_LIBS) $(OPENEXR_LIBS) $(OPENCV_LIBS) -lm

bin_PROGRAMS = src/svbrdf
src_svbrdf_SOURCES = src/main.c
src_svbrdf_LDADD = libsvbrdf.la
# OpenCV is C++: link with the C++ driver (automake's documented idiom)
nodist_EXTRA_src_svbrdf_SOURCES = src/cxx-link.cxx

# ---- kernels: installed under $(pkgdatadir)/kernels --------------------------
kernelsdir = $(pkgdatadir)/kernels
dist_kernels_DATA = \
	kernels/sv_port.h kernels/params.h kernels/flags.h kernels/model.h \
	kernels/rng.h kernels/capture.h kernels/dual.h kernels/model_dual.h \
	kernels/dft.cl kernels/estimate.cl kernels/synth.cl kernels/lm.cl

configsdir = $(pkgdatadir)/configs
dist_configs_DATA = configs/demo.json configs/demo-synth.json

EXTRA_DIST = README.md bootstrap docs demo scripts bench .ci/run

include tests/Makefile.inc
