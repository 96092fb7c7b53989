#!/usr/bin/env bash
# Counts the instructions the OpenCL kernels execute for one `volrender render`, with callgrind
# on PoCL's CPU device (one worker thread). Unlike wall time on a shared machine, the count is
# repeatable, so it shows what a kernel change buys. Prints instructions per kernel symbol and the
# total of the ray-march kernel's code. With VR_ANNOTATE=FILE it also writes the ray-march
# kernel's disassembly with each instruction's count to FILE, and prints the counts of its
# straight-line blocks (count x instructions), the quickest way to see where a kernel's time goes.
# With VR_CACHE_SIM=1, instead, it simulates the caches (callgrind's model: the host's L1d and
# last-level geometry) over the ray-march kernel only and prints its data reads and read misses,
# a repeatable measure of the memory traffic a layout causes (e.g. --storage dense vs bricks).
#   scripts/kernel_instructions.sh [render flags...]    e.g. --width 128 --height 128 --shadows rays
#   VR_ANNOTATE=ri.asm scripts/kernel_instructions.sh --width 128 --height 128
#   VR_CACHE_SIM=1 scripts/kernel_instructions.sh --procedural plume:512 --width 256 --height 256 --storage bricks
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
vr=${VOLRENDER:-$root/build/volrender}
command -v valgrind >/dev/null || { echo "kernel_instructions: needs valgrind" >&2; exit 1; }
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Compile (and cache) the kernels first, so callgrind sees only the run.
"$vr" render "$@" --out "$tmp/warm.pfm" >/dev/null
if [[ -n ${VR_CACHE_SIM:-} ]]; then
  # Collected only inside the kernel's work-group function, so the volume build is not counted.
  POCL_MAX_PTHREAD_COUNT=1 valgrind --tool=callgrind --cache-sim=yes --collect-atstart=no \
    --toggle-collect=_pocl_kernel_render_image_workgroup --callgrind-out-file="$tmp/cs.out" \
    "$vr" render "$@" --out "$tmp/run.pfm" >/dev/null 2>"$tmp/valgrind.log"
  geometry=$(grep -o "simulated LL cache: .*" "$tmp/valgrind.log" | head -1 || true)
  python3 - "$tmp/cs.out" "$geometry" <<'PY'
import sys
events = totals = None
for line in open(sys.argv[1]):
    if line.startswith("events:"): events = line.split()[1:]
    if line.startswith("totals:") or line.startswith("summary:"): totals = [int(x) for x in line.split()[1:]]
c = dict(zip(events, totals))
print("%15d  render_image instructions" % c["Ir"])
print("%15d  data reads" % c["Dr"])
print("%15d  L1d read misses (lines from L2 or beyond)" % c["D1mr"])
print("%15d  last-level read misses (%s)" % (c["DLmr"], sys.argv[2] or "callgrind's default geometry"))
PY
  exit 0
fi
POCL_MAX_PTHREAD_COUNT=1 valgrind --tool=callgrind ${VR_ANNOTATE:+--dump-instr=yes} --callgrind-out-file="$tmp/cg.out" \
  "$vr" render "$@" --out "$tmp/run.pfm" >/dev/null 2>"$tmp/valgrind.log"
# Kernel code lives in the .so files of PoCL's cache: "<count> (<pct>) ???:<symbol> [<cache>/...so]".
callgrind_annotate "$tmp/cg.out" 2>/dev/null | grep -F "$POCL_CACHE_DIR" |
  sed -E 's/^ *([0-9,]+) .*:([A-Za-z_0-9]+) \[.*\/([a-z_]+)\/[^/]+\/[^/]+\.so\]$/\1 \3:\2/' |
  awk '{gsub(",", "", $1); printf "%15d  %s\n", $1, $2; total += $1} END {printf "%15d  total in kernel code\n", total}'

[[ -n ${VR_ANNOTATE:-} ]] || exit 0
# Per-instruction counts of render_image.so: callgrind names an object once ("ob=(N) path" or
# "cob=(N) path") and then by number; addresses are absolute or relative (+N/-N) to the last.
so=$(grep -o "/[^ ]*/render_image\.so" "$tmp/cg.out" | head -1)
[[ -n $so ]] || { echo "kernel_instructions: render_image.so not found in the profile" >&2; exit 1; }
objdump -d --no-show-raw-insn "$so" >"$tmp/ri.asm"
python3 - "$tmp/cg.out" "$tmp/ri.asm" "$VR_ANNOTATE" <<'PY'
import collections, re, sys
cg, asm, out = sys.argv[1:4]
names, costs, inside, last, after_call = {}, collections.Counter(), False, 0, False
for line in open(cg):
    m = re.match(r"(c?ob)=\((\d+)\)(?: (.*))?", line)
    if m:
        if m.group(3): names[m.group(2)] = m.group(3).strip()
        if m.group(1) == "ob": inside = names.get(m.group(2), "").endswith("/render_image.so")
        continue
    if line.startswith("calls="): after_call = True; continue
    if not inside or not re.match(r"(0x[0-9a-f]+|[+-]\d+|\*)(\s|$)", line): continue
    a, *rest = line.split()
    last = int(a, 16) if a.startswith("0x") else last + int(a) if a[0] in "+-" else last
    if after_call: after_call = False; continue  # a call's inclusive cost, not this instruction's
    if len(rest) >= 2: costs[last] += int(rest[1])
blocks = collections.Counter()
with open(out, "w") as f:
    for line in open(asm):
        m = re.match(r"\s*([0-9a-f]+):", line)
        c = costs.get(int(m.group(1), 16), 0) if m else 0
        if c:
            f.write("%12d %s" % (c, line))
            blocks[c] += 1
print("%15d  render_image instructions, by instruction in %s" % (sum(costs.values()), out))
for c, n in sorted(blocks.items(), key=lambda kv: -kv[0] * kv[1])[:12]:
    print("%15d  = %d x %d instructions" % (c * n, c, n))
PY
