#!/usr/bin/env bash
# Fresh Debian 12 machine to first image: installs what is missing (scripts/setup.sh, without the
# test tools), builds the volrender executable only (scripts/test.sh builds the rest: tests,
# volrender-mpi, the Python module), renders the default scene (a frame of the simulated smoke
# plume, data/README.md) to volrender.png with the OpenCL renderer.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh" "$root/build" --target volrender
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
"$root/build/volrender" render --out "$root/volrender.png"
echo "wrote $root/volrender.png"
