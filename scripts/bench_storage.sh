#!/usr/bin/env bash
# Brick against dense storage speed, in one run: `volrender bench --procedural plume:N
# --storage dense|bricks` alternated for ROUNDS rounds at each N, so that the load of a shared
# machine falls on both layouts alike. Per N it prints each layout's best frame (the least of
# every round's minimum), its samples per second in that frame, and the median over the rounds of the
# round's speed ratio (dense ms / bricks ms): above 1, bricks are faster.
#   scripts/bench_storage.sh [OUT_DIR]     (default: bench-storage/; JSON per run + summary)
#   env: SIZES="128 512" ROUNDS=5 RUNS=5 WIDTH=256 HEIGHT=256 GRADIENTS=stored
#        VOLRENDER=build/volrender BENCH_FLAGS="..." (more bench flags, e.g. --platform rusticl)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
vr=${VOLRENDER:-$root/build/volrender}
out=${1:-bench-storage}
mkdir -p "$out"
rm -f "$out"/storage_*.json "$out"/summary.txt
[[ -x "$vr" ]] || { echo "bench_storage: no $vr (build first)" >&2; exit 1; }
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
sizes=${SIZES:-128 512}
rounds=${ROUNDS:-5}
# shellcheck disable=SC2206  # BENCH_FLAGS is a list of words on purpose
extra=(${BENCH_FLAGS:-})
for n in $sizes; do
  for r in $(seq "$rounds"); do
    for storage in dense bricks; do
      "$vr" bench --procedural "plume:$n" --no-reference --storage "$storage" --gradients "${GRADIENTS:-stored}" \
        --runs "${RUNS:-5}" --warmup 1 --width "${WIDTH:-256}" --height "${HEIGHT:-256}" "${extra[@]}" \
        --json "$out/storage_${n}_${storage}_$r.json" >/dev/null
    done
  done
done
python3 - "$out" "$rounds" $sizes <<'PY' | tee "$out/summary.txt"
import json, statistics, sys
out, rounds, sizes = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
print(f"{'N':>5} {'layout':<7} {'best frame ms':>14} {'Msamples/s':>11} {'device MiB':>11}   speed bricks/dense")
for n in sizes:
    runs = {s: [json.load(open(f"{out}/storage_{n}_{s}_{r}.json")) for r in range(1, rounds + 1)]
            for s in ("dense", "bricks")}
    ratios = [d["frame_ms_min"] / b["frame_ms_min"] for d, b in zip(runs["dense"], runs["bricks"])]
    for s in ("dense", "bricks"):
        best = min(runs[s], key=lambda j: j["frame_ms_min"])
        if best["storage"] != s:
            sys.exit(f"bench_storage: asked for {s}, bench used {best['storage']}")
        tail = (f"   median {statistics.median(ratios):.3f}x over {rounds} rounds"
                f" (range {min(ratios):.3f}-{max(ratios):.3f})" if s == "bricks" else "")
        print(f"{n:>5} {s:<7} {best['frame_ms_min']:>14.2f} {(best['samples']['primary'] + best['samples']['shadow']) / best['frame_ms_min'] * 1e-3:>11.1f}"
              f" {best['volume_device_bytes'] / 2**20:>11.1f}{tail}")
PY
