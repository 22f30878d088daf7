#!/usr/bin/env bash
# Installs the Debian 12 packages granmix needs (DESIGN.md §5), only those missing.
# Idempotent: about a second when everything is present. Run as root.
set -euo pipefail
packages=(g++ cmake ninja-build pkg-config git libpetsc-real-dev libsundials-dev libhdf5-openmpi-dev
  libeigen3-dev nlohmann-json3-dev libcli11-dev libfmt-dev libgtest-dev libbenchmark-dev libtomlplusplus-dev openmpi-bin
  python3-matplotlib python3-h5py python3-numpy python3-dev python3-pybind11 pybind11-dev python3-pytest clang libclang-rt-14-dev libomp-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "granmix setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
