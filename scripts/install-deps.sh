#!/usr/bin/env bash
# Installs the Debian 12 packages flocsim needs to build, test, fuzz, render and plot, and to
# run sweeps (Snakemake; Slurm and munge for the one-node cluster of the Slurm sweep test).
# Idempotent and non-interactive; run as root (or through sudo).
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libhdf5-dev hdf5-tools
  libosmesa6-dev libpng-dev libstb-dev fonts-dejavu-core
  libtomlplusplus-dev libcli11-dev libfmt-dev
  libgtest-dev libbenchmark-dev nlohmann-json3-dev
  snakemake slurm-wlm munge
  python3-matplotlib python3-h5py python3-numpy python3-mdanalysis
  clang-14 libclang-rt-14-dev
  chromium  # the browser test of `flocsim report`
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: installed ${missing[*]}"
