#!/usr/bin/env bash
# Fresh Debian 12 machine to first image: installs what is missing, builds, renders the default
# scene (the procedural smoke plume) to volrender.png.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup.sh"
"$root/scripts/build.sh"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
"$root/build/volrender" slice --out "$root/volrender.png"
echo "wrote $root/volrender.png"
