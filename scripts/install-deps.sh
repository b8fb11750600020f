#!/bin/sh
# Installs the Debian 12 packages RAF needs to build, test and run, only when
# some are missing.  Run as root (or through sudo).
set -eu
PKGS="cmake ninja-build g++ pkg-config
paraview-dev python3-paraview libopenmpi-dev openmpi-bin
qtbase5-dev qttools5-dev libqt5svg5-dev qtxmlpatterns5-dev-tools libqt5opengl5-dev
libqt5x11extras5-dev libutfcpp-dev libavformat-dev libavcodec-dev libavutil-dev
libswscale-dev liblz4-dev libdouble-conversion-dev libnetcdf-dev
libnetcdf-cxx-legacy-dev libboost-dev libfreetype-dev libglew-dev libxml2-dev
libx11-dev libxt-dev libxcursor-dev libhdf5-openmpi-dev libhdf5-mpi-dev libogg-dev
libtheora-dev libjpeg-dev libtiff-dev libgl2ps-dev libexpat1-dev libjsoncpp-dev
libproj-dev libpq-dev libtbb-dev libglu1-mesa-dev libgl-dev liblzma-dev
libsqlite3-dev libeigen3-dev libgdal-dev libgtest-dev libpng-dev
python3-numpy python3-pytest python3-matplotlib python3-zfpy python3-venv python3-setuptools
python3-wheel python3-mpi4py xvfb xauth chromium gfortran"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -z "$missing" ]; then
  echo "install-deps: all Debian packages present"
  exit 0
fi
echo "install-deps: installing:$missing"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends $missing
