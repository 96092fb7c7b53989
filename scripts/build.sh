#!/usr/bin/env bash
# Configures and builds volrender (Release) into build/ (or $1).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
# The Python module is built for Debian's interpreter where it exists (the first python3 on PATH
# may be another one, without Debian's python3-numpy and python3-pytest).
python=()
if [[ -x /usr/bin/python3 ]]; then python=(-DPython3_EXECUTABLE=/usr/bin/python3); fi
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "${python[@]}" "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
