#!/usr/bin/env bash
# Installs the Debian 12 packages recal builds with, only those that are missing. Quick when nothing is missing.
# Usage: scripts/deps.sh [extra-package ...]
set -euo pipefail

packages=(
  cmake g++ make pkg-config git dpkg-dev
  libeigen3-dev libnanoflann-dev libopencv-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # FFmpeg's headers only: the Azure Kinect importer loads libavformat when it first reads a .mkv
  libavformat-dev libavcodec-dev libavutil-dev libjpeg-dev libpng-dev
  # the Python module (Debian's /usr/bin/python3) and its tests: pytest, the Open3D cross-check, YAML parsing of the
  # export formats, and pip installing the package into a virtual environment (docs/USER_GUIDE.md, "Python")
  python3-dev python3-numpy pybind11-dev python3-pybind11 python3-pytest python3-open3d python3-yaml
  python3-setuptools python3-wheel python3-pip python3-venv
  "$@"
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

echo "[recal] installing Debian packages: ${missing[*]}"
as_root=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "[recal] need root or sudo to install: ${missing[*]}" >&2; exit 2; }
  as_root=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
