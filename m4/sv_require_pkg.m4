# SV_REQUIRE_PKG(VARIABLE-PREFIX, PKG-CONFIG-MODULE, DEBIAN-PACKAGES)
# ------------------------------------------------------------------
# Like PKG_CHECK_MODULES, but a missing module stops configure with a single
# line that names the module and the Debian packages that provide it, so a
# newcomer knows exactly what to install.
AC_DEFUN([SV_REQUIRE_PKG], [
  PKG_CHECK_MODULES([$1], [$2], [],
    [AC_MSG_ERROR([missing package: pkg-config module '$2' not found (Debian: apt-get install $3)])])
])
