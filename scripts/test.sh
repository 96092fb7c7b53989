#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite on the default OpenCL device
# (PoCL on a machine without a GPU). Device tests fail, never skip, when there is no device.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh" --test
"$root/scripts/build.sh"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
echo "== OpenCL devices"
"$root/build/volrender" devices
echo "== test suite (Release)"
ctest --test-dir "$root/build" -j"$(nproc)" --output-on-failure
