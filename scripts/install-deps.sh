#!/bin/sh
# Installs the Debian packages hydrobench builds and tests with, if any is missing.
# Without root it prints the exact apt-get command and stops (exit 1).
set -eu
PKGS="cmake make g++ pkg-config libcgal-dev libtbb-dev libhdf5-dev nlohmann-json3-dev \
libgtest-dev libbenchmark-dev gnuplot-nox python3-yt python3-h5py python3-numpy \
paraview python3-paraview python3-meshio python3-matplotlib python3-scipy chromium \
libopenmpi-dev openmpi-bin"
missing=""
for p in $PKGS; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done
[ -z "$missing" ] && exit 0
echo "hydrobench: missing Debian packages:$missing"
if [ "$(id -u)" -ne 0 ]; then
  echo "run as root:  apt-get update && apt-get install -y --no-install-recommends$missing"
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -q || true
apt-get install -y -q --no-install-recommends $missing
