#!/usr/bin/env bash
# Installs every build and test dependency of MFCalib-Sim from Debian 12 packages.
# Runs as root, or through sudo when not root. Nothing is downloaded outside apt.
set -euo pipefail

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps.sh: must run as root or with sudo available" >&2; exit 1
  fi
fi

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libceres-dev libopencv-dev libpcl-dev
  libembree-dev libtbb-dev
  libopenimageio-dev openimageio-tools
  libtinygltf-dev nlohmann-json3-dev libyaml-cpp-dev libcli11-dev zlib1g-dev
  libgtest-dev libgmock-dev
  librosbag-storage-dev libroslz4-dev libbz2-dev libsqlite3-dev libsensor-msgs-dev
  python3-dev pybind11-dev python3-numpy python3-matplotlib python3-pytest
  slurm-wlm munge
)

export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y --no-install-recommends "${PACKAGES[@]}"
