#!/usr/bin/env bash
# Install the Debian 12 packages pyrobed needs to build, test and plot. Idempotent: packages already
# present are skipped. Run as root (or with sudo) on a fresh Debian 12 machine.
#   --slurm   also install Slurm (slurm-wlm 22.05 on Debian 12) and munge, for `pyrobed submit`
#             and the local one-node Slurm the `slurm` ctest label starts (deploy/slurm/test/).
set -euo pipefail

with_slurm=0
for arg in "$@"; do
  case "$arg" in
    --slurm) with_slurm=1 ;;
    -h | --help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "install-deps: unknown option '$arg' (allowed: --slurm)" >&2; exit 1 ;;
  esac
done

packages=(
  # toolchain
  build-essential cmake pkg-config clang-format-14
  # MPI and numerics
  openmpi-bin libopenmpi-dev libeigen3-dev libhypre-dev
  # I/O: parallel HDF5 (MPI flavour only) and VTK 9
  libhdf5-openmpi-dev libvtk9-dev
  # case files, command line, tests
  libtomlplusplus-dev libcli11-dev catch2 nlohmann-json3-dev
  # plotting helpers (run with /usr/bin/python3)
  python3-matplotlib python3-h5py python3-scipy
)
if [[ $with_slurm -eq 1 ]]; then
  # cluster runs: Slurm controller, node daemon and client commands; munge authentication
  packages+=(slurm-wlm munge)
fi

if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1; then SUDO=sudo; else
    echo "install-deps: must run as root (or have sudo)" >&2; exit 1; fi
else
  SUDO=""
fi

missing=()
for p in "${packages[@]}"; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    echo "install-deps: $p already installed"
  else
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present, nothing to do"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q || { echo "install-deps: apt-get update failed" >&2; exit 1; }
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}" ||
  { echo "install-deps: apt-get install failed for: ${missing[*]}" >&2; exit 1; }
echo "install-deps: done"
