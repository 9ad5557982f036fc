# svbrdf: per-pixel anisotropic SVBRDF capture by Fourier analysis (Fichet et al. 2016)
AC_PREREQ([2.69])
AC_INIT([svbrdf], [0.1.0], [], [svbrdf])
AC_CONFIG_SRCDIR([src/main.c])
AC_CONFIG_AUX_DIR([build-aux])
AC_CONFIG_MACRO_DIR([m4])
AC_CONFIG_HEADERS([config.h])
AM_INIT_AUTOMAKE([foreign subdir-objects -Wall -Werror parallel-tests color-tests])
AM_SILENT_RULES([yes])

AC_PROG_CC
AC_USE_SYSTEM_EXTENSIONS
AC_PROG_CXX
AM_PROG_AR
LT_INIT([disable-shared])
PKG_PROG_PKG_CONFIG

# Required libraries: each missing one stops configure with one line naming
# the pkg-config module and the Debian package that provides it.
SV_REQUIRE_PKG([OPENCL], [OpenCL], [ocl-icd-opencl-dev opencl-headers])
SV_REQUIRE_PKG([PNG], [libpng16], [libpng-dev])
SV_REQUIRE_PKG([CJSON], [libcjson], [libcjson-dev])
SV_REQUIRE_PKG([OPENEXR], [OpenEXR], [libopenexr-dev])

# OpenCV is optional: it brings image alignment and non-PNG inputs.
AC_ARG_WITH([opencv],
  [AS_HELP_STRING([--without-opencv], [build without OpenCV (no alignment, PNG inputs only)])],
  [], [with_opencv=yes])
have_opencv=no
AS_IF([test "x$with_opencv" != xno], [
  SV_REQUIRE_PKG([OPENCV], [opencv4], [libopencv-dev])
  have_opencv=yes
  AC_DEFINE([HAVE_OPENCV], [1], [Define to 1 when OpenCV is used for alignment and non-PNG inputs])
])
AM_CONDITIONAL([HAVE_OPENCV], [test "x$have_opencv" = xyes])

# libtiff streams TIFF by strips or tiles (src/tiffread.c)
# where OpenCV would decode each image whole, and reads the layouts OpenCV
# 4.6 gets wrong; --without-libtiff leaves every TIFF to OpenCV.
AC_ARG_WITH([libtiff],
  [AS_HELP_STRING([--without-libtiff], [read TIFF through OpenCV (whole images) instead of streaming it through libtiff])],
  [], [with_libtiff=yes])
have_libtiff=no
AS_IF([test "x$with_libtiff" != xno], [
  SV_REQUIRE_PKG([TIFF], [libtiff-4], [libtiff-dev])
  have_libtiff=yes
  AC_DEFINE([HAVE_LIBTIFF], [1], [Define to 1 when TIFF is streamed through libtiff])
])
AM_CONDITIONAL([HAVE_LIBTIFF], [test "x$have_libtiff" = xyes])

# MPI is optional: `mpirun -np K svbrdf fit` splits the bands among K
# processes (docs/fit.md, "Several machines").  Used when Open MPI's
# pkg-config module is there, unless --without-mpi; --with-mpi requires it.
AC_ARG_WITH([mpi],
  [AS_HELP_STRING([--with-mpi], [build with MPI (Open MPI, pkg-config ompi-c; default: when found)])],
  [], [with_mpi=check])
have_mpi=no
AS_IF([test "x$with_mpi" = xyes], [
  SV_REQUIRE_PKG([MPI], [ompi-c], [libopenmpi-dev openmpi-bin])
  have_mpi=yes
], [test "x$with_mpi" = xcheck], [
  PKG_CHECK_MODULES([MPI], [ompi-c], [have_mpi=yes], [have_mpi=no])
])
AS_IF([test "x$have_mpi" = xyes], [
  AC_DEFINE([HAVE_MPI], [1], [Define to 1 when built with MPI (bands split among processes)])
])
AM_CONDITIONAL([HAVE_MPI], [test "x$have_mpi" = xyes])
AC_MSG_NOTICE([MPI: $have_mpi])

# AddressSanitizer and UndefinedBehaviorSanitizer on the host code (the
# kernels run in the OpenCL driver and are not instrumented).  make
# distcheck builds this way, so the test suite runs under them in CI.
AC_ARG_ENABLE([sanitizers],
  [AS_HELP_STRING([--enable-sanitizers], [build the host code with ASan and UBSan])],
  [], [enable_sanitizers=no])
SANITIZE_CFLAGS=
SANITIZE_LDFLAGS=
AS_IF([test "x$enable_sanitizers" = xyes], [
  SANITIZE_CFLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g"
  SANITIZE_LDFLAGS="-fsanitize=address,undefined"
  save_CFLAGS=$CFLAGS
  save_LDFLAGS=$LDFLAGS
  CFLAGS="$CFLAGS $SANITIZE_CFLAGS"
  LDFLAGS="$LDFLAGS $SANITIZE_LDFLAGS"
  AC_MSG_CHECKING([whether $CC links with -fsanitize=address,undefined])
  AC_LINK_IFELSE([AC_LANG_PROGRAM([], [])], [AC_MSG_RESULT([yes])],
    [AC_MSG_RESULT([no])
     AC_MSG_ERROR([--enable-sanitizers: $CC cannot build with ASan and UBSan (Debian: apt-get install gcc; libasan and libubsan come with it)])])
  CFLAGS=$save_CFLAGS
  LDFLAGS=$save_LDFLAGS
  AC_DEFINE([SV_SANITIZERS], [1], [Define to 1 in a build with ASan and UBSan])
])
AC_SUBST([SANITIZE_CFLAGS])
AC_SUBST([SANITIZE_LDFLAGS])

# The OpenCL 1.2 API is what every ICD we target (PoCL, rusticl, NVIDIA) offers.
AC_DEFINE([CL_TARGET_OPENCL_VERSION], [120], [OpenCL API version used by the host code])

AC_SEARCH_LIBS([sqrt], [m])
AC_SEARCH_LIBS([pthread_create], [pthread], [],
  [AC_MSG_ERROR([no POSIX threads (pthread_create): the band reader needs them])])
AC_CHECK_FUNCS([isatty])

AC_CONFIG_FILES([Makefile])
AC_OUTPUT

AC_MSG_NOTICE([svbrdf $PACKAGE_VERSION: OpenCV ${have_opencv}, libtiff ${have_libtiff}, sanitizers ${enable_sanitizers}])
