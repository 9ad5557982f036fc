# tests/Makefile.inc: the test suite (included from Makefile.am).
TEST_EXTENSIONS = .sh
SH_LOG_COMPILER = $(SHELL)
AM_TESTS_ENVIRONMENT = \
	mkdir -p "$(abs_top_builddir)/tests/work"; \
	SVBRDF_BIN='$(abs_top_builddir)/src/svbrdf'; export SVBRDF_BIN; \
	SVBRDF='$(abs_top_srcdir)/tests/svbrdf-checked'; export SVBRDF; \
	TOOLS='$(abs_top_builddir)/tests'; export TOOLS; \
	SRCDIR='$(abs_top_srcdir)'; export SRCDIR; \
	SVBRDF_CACHE_DIR='$(abs_top_builddir)/tests/cache/svbrdf'; export SVBRDF_CACHE_DIR; \
	POCL_CACHE_DIR='$(abs_top_builddir)/tests/cache/pocl'; export POCL_CACHE_DIR; \
	WORKDIR='$(abs_top_builddir)/tests/work'; export WORKDIR; \
	LSAN_OPTIONS='suppressions=$(abs_top_srcdir)/tests/lsan.supp:print_suppressions=0'; export LSAN_OPTIONS; \
	ASAN_OPTIONS='detect_leaks=0:detect_odr_violation=0'; export ASAN_OPTIONS; \
	UBSAN_OPTIONS='print_stacktrace=1:halt_on_error=1'; export UBSAN_OPTIONS;

check_PROGRAMS =
TESTS =

# host unit tests and the tools the shell tests use
TEST_LDADD = libsvbrdf.la
check_PROGRAMS += tests/test_dft tests/test_ndf_norm tests/test_canonical tests/test_png_capture \
	tests/test_exr_roundtrip tests/mapstat tests/synth_check tests/maps_check tests/test_jacobian \
	tests/relight_check tests/dump_pixels tests/png2ppm tests/test_exr_inputs tests/test_regressions \
	tests/nanscan tests/flagfrac tests/gltf_check tests/image_rows tests/clip_exr tests/test_spell
tests_test_dft_LDADD = $(TEST_LDADD)
tests_test_ndf_norm_LDADD = $(TEST_LDADD)
tests_test_canonical_LDADD = $(TEST_LDADD)
tests_test_png_capture_LDADD = $(TEST_LDADD)
tests_test_exr_roundtrip_LDADD = $(TEST_LDADD)
tests_mapstat_LDADD = $(TEST_LDADD)
tests_synth_check_LDADD = $(TEST_LDADD)
tests_maps_check_LDADD = $(TEST_LDADD)
tests_test_jacobian_LDADD = -lm
tests_relight_check_LDADD = $(TEST_LDADD)
tests_dump_pixels_LDADD = $(TEST_LDADD)
tests_png2ppm_LDADD = $(TEST_LDADD)
tests_test_exr_inputs_LDADD = $(TEST_LDADD)
tests_test_regressions_LDADD = $(TEST_LDADD)
tests_nanscan_LDADD = $(TEST_LDADD)
tests_flagfrac_LDADD = $(TEST_LDADD)
tests_gltf_check_LDADD = $(TEST_LDADD)
tests_image_rows_LDADD = $(TEST_LDADD)
tests_clip_exr_LDADD = $(TEST_LDADD)
tests_test_spell_LDADD = $(TEST_LDADD)
nodist_EXTRA_tests_test_dft_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_test_ndf_norm_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_test_canonical_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_test_png_capture_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_test_exr_roundtrip_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_mapstat_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_synth_check_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_maps_check_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_relight_check_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_dump_pixels_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_png2ppm_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_test_exr_inputs_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_test_regressions_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_nanscan_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_flagfrac_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_gltf_check_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_image_rows_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_clip_exr_SOURCES = src/cxx-link.cxx
nodist_EXTRA_tests_test_spell_SOURCES = src/cxx-link.cxx
# OpenCV's own encoder, for the OpenCV reader's test (which skips without it)
if HAVE_OPENCV
check_PROGRAMS += tests/cv_convert
tests_cv_convert_SOURCES = tests/cv_convert.cpp
tests_cv_convert_LDADD = $(OPENCV_LIBS)
endif

# test_compare.sh first: its rusticl part waits minutes for llvmpipe to
# build lm.cl, on one core, while the other tests run beside it.
TESTS += tests/test_compare.sh tests/test_ndf_norm tests/test_canonical tests/test_png_capture tests/test_exr_roundtrip \
	tests/test_dft tests/test_spell tests/test_cli.sh tests/test_config_errors.sh tests/test_synth_host.sh \
	tests/test_estimate_phi_a.sh tests/test_maps_manifest.sh tests/test_jacobian \
	tests/test_fit_one_ring.sh tests/test_fit_two_rings.sh tests/test_fit_noise_free.sh \
	tests/test_fit_independent.sh tests/test_memory.sh tests/test_resume.sh \
	tests/test_ppm_inputs.sh tests/test_exposure.sh tests/test_exr_inputs tests/test_regressions \
	tests/test_extremes.sh tests/test_bad_captures.sh tests/test_device_memory.sh \
	tests/test_full_disk.sh tests/test_environment.sh tests/test_mask.sh tests/test_bands.sh \
	tests/test_calibration.sh tests/test_align.sh tests/test_memory_4096.sh \
	tests/test_render.sh tests/test_export.sh tests/test_report.sh \
	tests/test_browser.sh tests/test_multi_device.sh tests/test_mpi.sh tests/test_gltf_render.sh \
	tests/test_lanes.sh tests/test_fit_flat_ring.sh tests/test_opencv_inputs.sh \
	tests/test_independent_capture.sh tests/test_png_layouts.sh tests/test_demo.sh tests/test_tiff_stack.sh \
	tests/test_glob.sh tests/test_ring_frame.sh tests/test_rig.sh tests/test_set.sh tests/test_clipping.sh tests/test_inspect.sh \
	tests/test_flat_field.sh tests/test_missing_shots.sh tests/test_uneven_lights.sh tests/test_zigzag_ring.sh tests/test_rule_hint.sh tests/test_near_light.sh \
	tests/test_near_camera.sh tests/test_outliers.sh tests/test_brackets.sh tests/test_manpage.sh tests/test_completion.sh tests/test_configs.sh

EXTRA_DIST += tests/regressions tests/lsan.supp tests/svbrdf-checked tests/lib.sh tests/testutil.h tests/refmodel.h tests/independent_fit.py tests/relight_sigma.py \
	tests/test_fit_independent.sh tests/test_memory.sh tests/test_fit_one_ring.sh \
	tests/test_fit_two_rings.sh tests/test_fit_noise_free.sh tests/test_cli.sh tests/test_config_errors.sh tests/test_synth_host.sh \
	tests/test_estimate_phi_a.sh tests/test_maps_manifest.sh tests/test_resume.sh \
	tests/test_ppm_inputs.sh tests/test_exposure.sh tests/test_extremes.sh \
	tests/test_bad_captures.sh tests/make_bad_png.py tests/test_device_memory.sh \
	tests/test_full_disk.sh tests/test_environment.sh tests/test_mask.sh tests/test_bands.sh \
	tests/test_calibration.sh tests/test_flat_field.sh tests/test_missing_shots.sh tests/test_uneven_lights.sh tests/test_zigzag_ring.sh tests/test_rule_hint.sh tests/test_near_light.sh tests/test_near_camera.sh tests/test_align.sh tests/warp_check.py \
	tests/test_outliers.sh tests/test_brackets.sh tests/make_brackets.py tests/test_manpage.sh tests/installcheck.sh tests/test_completion.sh tests/test_configs.sh \
	tests/test_memory_4096.sh tests/test_render.sh tests/png_compare.py \
	tests/test_compare.sh tests/test_export.sh tests/gltf_validate.js tests/test_report.sh \
	tests/test_browser.sh tests/browser_check.js tests/pngread.py tests/png_psnr.py tests/report_data.py tests/report_fits.py \
	tests/test_multi_device.sh tests/test_mpi.sh tests/test_gltf_render.sh tests/gltf_threejs.js \
	tests/test_lanes.sh tests/test_fit_flat_ring.sh tests/test_opencv_inputs.sh \
	tests/test_independent_capture.sh tests/independent_capture.py \
	tests/test_png_layouts.sh tests/make_png_layouts.py tests/make_tiff.py tests/make_pam.py tests/test_demo.sh tests/make_exif.py \
	tests/test_tiff_stack.sh tests/test_glob.sh tests/test_ring_frame.sh tests/test_rig.sh tests/make_pin.py tests/test_set.sh \
	tests/test_clipping.sh tests/clip_pngs.py tests/test_inspect.sh

# make installcheck (and so make distcheck): the installed tool and files
installcheck-local: tests/relight_check
	@$(AM_TESTS_ENVIRONMENT) $(SHELL) $(srcdir)/tests/installcheck.sh '$(bindir)' '$(pkgdatadir)' \
		'$(mandir)' '$(docdir)' '$(datadir)'

clean-local:
	rm -rf tests/work tests/cache fuzz/work fuzz/fuzz_config fuzz/fuzz_png fuzz/fuzz_ppm fuzz/fuzz_exr fuzz/fuzz_tiff fuzz/fuzz_exif
