#!/usr/bin/env bash
# The viewer's latency through the headless browser (docs/viewer.md): drag event -> next frame
# painted (p50, p95), last event -> still frame, on the default scene on PoCL in a 768x768 view;
# browser, server and device on this machine, loopback only.
#   scripts/bench_viewer.sh [--drags N] [--soak MINUTES] [--size PX] [--json FILE] [-- viewer options]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
VOLRENDER_VIEW_SETUP_ONLY=1 "$root/scripts/view.sh"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
export VOLRENDER_VIEW_PYTHON=${VOLRENDER_VIEW_PYTHON:-$root/build/viewer-venv/bin/python}
cd "$root/build"
exec /usr/bin/python3 "$root/scripts/bench_viewer.py" "$@"
