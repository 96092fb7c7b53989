#!/usr/bin/env bash
# Fresh Debian 12 machine to first image: installs what is missing, builds, renders the default
# scene (a frame of the simulated smoke plume, data/README.md) to volrender.png with the OpenCL renderer.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
"$root/build/volrender" render --out "$root/volrender.png"
echo "wrote $root/volrender.png"
