#!/usr/bin/env bash
# Installs the Debian 12 packages avatar-eval needs to build, test and run.
# Idempotent: packages already present are not reinstalled and apt is not
# touched at all when everything is there.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  libembree-dev libtbb-dev
  libopenimageio-dev openimageio-tools libopenexr-dev
  libopencv-dev libopencv-contrib-dev opencv-data
  libceres-dev libeigen3-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev libxml2-dev
  libglm-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  espeak-ng libespeak-ng-dev
  ffmpeg
  libzip-dev python3-numpy python3-yaml
  libmeshoptimizer-dev libdraco-dev gltfpack draco
  libtinyobjloader-dev
  libnanoflann-dev
  libonnx-dev libprotobuf-dev python3-onnx
  python3-dev pybind11-dev python3-pytest
  slurm-wlm munge
  # scripts/fuzz.sh: clang, and libFuzzer (libclang_rt.fuzzer), which clang only recommends
  clang libclang-rt-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
