#!/bin/sh
# Installs the Debian 12 packages svbrdf needs to build, run and test, when
# any is missing (run as root).  Nothing else is downloaded.
set -e
packages="build-essential pkg-config autoconf automake libtool
  ocl-icd-opencl-dev opencl-headers pocl-opencl-icd mesa-opencl-icd clinfo
  libpng-dev libcjson-dev libopenexr-dev libopencv-dev
  python3 python3-numpy python3-scipy"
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
