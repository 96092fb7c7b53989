#!/usr/bin/env bash
# Counts the instructions the OpenCL kernels execute for one `volrender render`, with callgrind
# on PoCL's CPU device (one worker thread). Unlike wall time on a shared machine, the count is
# repeatable, so it shows what a kernel change buys. Prints instructions per kernel symbol and the
# total of the ray-march kernel's code.
#   scripts/kernel_instructions.sh [render flags...]    e.g. --width 128 --height 128 --shadows rays
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
vr=${VOLRENDER:-$root/build/volrender}
command -v valgrind >/dev/null || { echo "kernel_instructions: needs valgrind" >&2; exit 1; }
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Compile (and cache) the kernels first, so callgrind sees only the run.
"$vr" render "$@" --out "$tmp/warm.pfm" >/dev/null
POCL_MAX_PTHREAD_COUNT=1 valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.out" \
  "$vr" render "$@" --out "$tmp/run.pfm" >/dev/null 2>"$tmp/valgrind.log"
# Kernel code lives in the .so files of PoCL's cache: "<count> (<pct>) ???:<symbol> [<cache>/...so]".
callgrind_annotate "$tmp/cg.out" 2>/dev/null | grep -F "$POCL_CACHE_DIR" |
  sed -E 's/^ *([0-9,]+) .*:([A-Za-z_0-9]+) \[.*\/([a-z_]+)\/[^/]+\/[^/]+\.so\]$/\1 \3:\2/' |
  awk '{gsub(",", "", $1); printf "%15d  %s\n", $1, $2; total += $1} END {printf "%15d  total in kernel code\n", total}'
