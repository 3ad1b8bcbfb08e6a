#!/usr/bin/env bash
# Install navmc's build and run dependencies from Debian packages. Idempotent: installs only what
# is missing, and does nothing (no network) when everything is present.
set -euo pipefail

packages=(
  build-essential cmake git pkg-config
  libeigen3-dev libtbb-dev libhdf5-dev hdf5-tools
  libbenchmark-dev libgtest-dev libgmock-dev
  librandom123-dev libgeographiclib-dev libcli11-dev libtoml11-dev libfmt-dev libboost-math-dev
  nlohmann-json3-dev
  libopenmpi-dev openmpi-bin
  python3 python3-h5py python3-numpy python3-matplotlib
  rtklib
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
