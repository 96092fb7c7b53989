#!/usr/bin/env bash
# Installs the Debian 12 packages volrender needs, only those that are missing. Idempotent,
# non-interactive, works as root (or through sudo).
#   scripts/setup.sh          build and run dependencies (ffmpeg: the encoder of video output)
#   scripts/setup.sh --test   also the test tools (Oclgrind, clang with libFuzzer/sanitizer runtimes,
#                             OpenEXR's exrheader, OpenVDB's vdb_render: docs/media.md) and Mesa's OpenCL ICD (rusticl on llvmpipe: a
#                             second implementation the device tests run on), and the viewer's
#                             test browser (Debian's chromium, chromium-driver, python3-selenium; docs/viewer.md)
set -euo pipefail

packages=(g++ make cmake pkg-config ocl-icd-opencl-dev opencl-headers pocl-opencl-icd clinfo
          libglm-dev libstb-dev catch2 libcli11-dev nlohmann-json3-dev zlib1g-dev nettle-dev
          libpng-dev libopenexr-dev ffmpeg python3-dev pybind11-dev python3-numpy python3-venv
          libopenvdb-dev libnanovdb-dev libboost-iostreams-dev
          openmpi-bin libopenmpi-dev  # OpenMPI: volrender-mpi and its tests (docs/mpi.md)
          ccache)  # the viewer's venv build reuses build/'s objects (scripts/build.sh, view.sh)
if [[ "${1:-}" == "--test" ]]; then
  packages+=(oclgrind clang libclang-rt-14-dev openexr python3-pytest mesa-opencl-icd libopenvdb-tools
            chromium chromium-driver python3-selenium)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then sudo="sudo"; fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
