#!/usr/bin/env bash
# The standard benchmark set, side by side in one run on one machine (compare ratios, not
# absolute times, on shared machines): the procedural plume:128 (64x128x64, the default scene
# until the simulated plume replaced it; docs/performance.md's table was measured on it) at 512x512 without shadows, with shadow
# rays and with the light volume, nearest and trilinear, gradients on the fly, densities from a
# 3-D image; scaling with image size, volume size and
# step. Writes bench.csv, one JSON per run and PNG plots (gnuplot, installed if missing: a
# benchmark-only dependency) into OUT_DIR.
#   scripts/bench.sh [OUT_DIR] [extra volrender flags...]     (default OUT_DIR: bench/)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/bench}
shift || true
extra=("$@")
vr=${VOLRENDER:-$root/build/volrender}
[[ -x "$vr" ]] || { echo "bench: build first (scripts/build.sh); $vr not found" >&2; exit 1; }
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
runs=${BENCH_RUNS:-5}
mkdir -p "$out"
csv="$out/bench.csv"
echo "group,label,x,frame_ms_median,frame_ms_min,ray_march_ms,samples_per_second,reference_frame_ms,speedup_vs_reference,reference_frame_ms_min,speedup_vs_reference_min" >"$csv"

run() {  # group label x flags...
  local group=$1 label=$2 x=$3
  shift 3
  local json="$out/${group}_${label}.json"
  "$vr" bench --runs "$runs" --warmup 1 --json "$json" "$@" "${extra[@]}" >/dev/null
  python3 - "$json" "$group" "$label" "$x" >>"$csv" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
f = lambda v: "" if v is None else f"{v:.6g}"
print(",".join([sys.argv[2], sys.argv[3], sys.argv[4], f(j["frame_ms_median"]), f(j["frame_ms_min"]),
                f(j["kernels"]["ray_march_ms_median"]), f(j["samples_per_second"]),
                f(j["reference_frame_ms"]), f(j["speedup_vs_reference"]),
                f(j.get("reference_frame_ms_min")), f(j.get("speedup_vs_reference_min"))]))
PY
  tail -n 1 "$csv"
}

# docs/performance.md's bench table means the procedural plume: name it, whatever the default scene is.
plume=(--procedural plume:128)
echo "== standard set: procedural plume:128, 512x512"
run standard trilinear 0 "${plume[@]}" --interp trilinear
run standard nearest 0 "${plume[@]}" --interp nearest
run standard trilinear_shadow_rays 0 "${plume[@]}" --shadows rays --light-offset 5,0,0
run standard trilinear_light_volume 0 "${plume[@]}" --shadows volume --light-offset 5,0,0
run standard nearest_shadow_rays 0 "${plume[@]}" --interp nearest --shadows rays --light-offset 5,0,0
run standard no_skipping_no_ert 0 "${plume[@]}" --no-empty-space-skipping --early-termination 1
run standard trilinear_gradients_on_the_fly 0 "${plume[@]}" --interp trilinear --gradients on-the-fly
run standard trilinear_image_fetch 0 "${plume[@]}" --interp trilinear --density-fetch image
echo "== image size"
for n in 256 512 768 1024; do run image "$n" "$n" --width "$n" --height "$n" "${plume[@]}" --no-reference; done
echo "== volume size (plume:N)"
for n in 64 128 192 256; do run volume "$n" "$n" --procedural "plume:$n" --no-reference; done
echo "== step"
for dt in 0.01 0.005 0.0025; do run step "$dt" "$dt" --dt "$dt" "${plume[@]}" --no-reference; done

if ! command -v gnuplot >/dev/null; then
  sudo=""; [[ $(id -u) -ne 0 ]] && sudo="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends gnuplot-nox >/dev/null || true
fi
if command -v gnuplot >/dev/null; then
  for g in image volume step; do
    grep "^$g," "$csv" | cut -d, -f3,4,6 | tr , ' ' >"$out/$g.dat"
  done
  gnuplot <<GP
set terminal pngcairo size 1200,380 font ",10"
set output "$out/bench.png"
set multiplot layout 1,3 title "volrender bench: frame time (median of $runs) on $("$vr" devices | sed -n 's/^  device 0: //p' | head -1)"
set grid
set ylabel "ms"
set key left top
set xlabel "image side (pixels)"
plot "$out/image.dat" using 1:2 with linespoints title "frame", "" using 1:3 with linespoints title "ray-march kernel"
set xlabel "plume N (volume N/2 x N x N/2)"
plot "$out/volume.dat" using 1:2 with linespoints title "frame", "" using 1:3 with linespoints title "ray-march kernel"
set xlabel "dt (world units)"
set logscale x 2
plot "$out/step.dat" using 1:2 with linespoints title "frame", "" using 1:3 with linespoints title "ray-march kernel"
unset multiplot
GP
  echo "bench: wrote $out/bench.png"
fi
echo "bench: wrote $csv"
