#!/usr/bin/env bash
# Configures and builds volrender (Release) into build/ (or $1): everything (the executables, the
# tests, the Python module), or with `--target NAME` (repeatable) only those targets and what they
# need (scripts/quickstart.sh: --target volrender). Other arguments go to CMake's configure step.
#   scripts/build.sh [BUILD_DIR [--target NAME]... [-DOPTION=VALUE]...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
configure=()
targets=()
while (($#)); do
  if [[ $1 == --target ]]; then
    (($# >= 2)) || { echo "build.sh: --target needs a name" >&2; exit 2; }
    targets+=(--target "$2")
    shift 2
  else
    configure+=("$1")
    shift
  fi
done
# The Python module is built for Debian's interpreter where it exists (the first python3 on PATH
# may be another one, without Debian's python3-numpy and python3-pytest).
python=()
if [[ -x /usr/bin/python3 ]]; then python=(-DPython3_EXECUTABLE=/usr/bin/python3); fi
# ccache (scripts/setup.sh installs it) for a build folder's first configure: the viewer's venv build
# (scripts/view.sh) compiles the same sources with the same flags, so it takes their objects from
# the cache. CMake reads the variable only when it creates a build folder: one that exists keeps
# its compiler rules (no rebuild of what it has).
if [[ -z "${CMAKE_CXX_COMPILER_LAUNCHER+x}" ]] && command -v ccache >/dev/null; then
  export CMAKE_CXX_COMPILER_LAUNCHER=ccache
fi
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "${python[@]}" "${configure[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)" "${targets[@]}"
