#!/bin/sh
# Installs the Debian 12 packages svbrdf needs to build, run and test, when
# any is missing (run as root), and the npm packages the browser and glTF
# tests use (gltf-validator, playwright-core, three: installed globally, with
# their versions pinned; Debian's chromium is the browser). groff-base:
# test_manpage.sh lints the manual page with it.
set -e
packages="build-essential pkg-config autoconf automake libtool
  ocl-icd-opencl-dev opencl-headers pocl-opencl-icd mesa-opencl-icd clinfo
  libpng-dev libcjson-dev libopenexr-dev libopencv-dev libtiff-dev
  python3 python3-numpy python3-scipy chromium libopenmpi-dev openmpi-bin groff-base"
# node and npm: Debian's, unless a node is already there (it brings its npm)
command -v npm >/dev/null 2>&1 || packages="$packages nodejs npm"
missing=
for p in $packages; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "install-deps: installing$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    # shellcheck disable=SC2086
    apt-get install -y -qq --no-install-recommends $missing
else
    echo "install-deps: all packages present"
fi

npm_packages="gltf-validator@2.0.0-dev.3.10 playwright-core@1.66.0 three@0.187.0"
root=$(npm root -g)
missing=
for p in $npm_packages; do
    [ -f "$root/${p%@*}/package.json" ] || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "install-deps: npm install -g$missing"
    # shellcheck disable=SC2086
    npm install -g --no-fund --no-audit $missing
fi
