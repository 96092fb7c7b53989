#!/usr/bin/env bash
# --classifier media against OpenVDB's own renderer and against the report classifier, in one run
# on one machine (docs/media.md):
# 1. The same model as OpenVDB's VolumeRender (vdb_render, Debian's libopenvdb-tools): the default
#    scene's smoke (data/smoke_plume.nrrd) written as a .vdb with voxel size 1, rendered by both with
#    the same camera, directional light, absorption and scattering per voxel, primary and shadow
#    steps, vdb_render's shadow gain 0 and its cutoff near 0 (volrender's early termination at
#    the same transmittance); `volrender diff` of the two linear images (mean absolute
#    difference; goal at most 0.02), the heat map and both PNGs.
# 2. Speed at SIZE x SIZE (default 512), vdb_render's own "ray-tracing" time against volrender's
#    frame, shadow rays and the light volume: with the same thread count (vdb_render -cpus = the
#    cores PoCL uses; the CPU time of that run is printed beside it, since vdb_render's volume
#    renderer kept one core busy whatever -cpus said) and with one thread each (-cpus 1,
#    POCL_MAX_PTHREAD_COUNT=1); and media against the report classifier with shadow rays and
#    without on the same scene (`volrender bench`, ROUNDS alternating rounds, the minimum
#    ray-march kernel time of each).
#   scripts/media_compare.sh OUT_DIR [--size PIXELS] [--rounds R]
# Environment: VOLRENDER (default build/volrender).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: scripts/media_compare.sh OUT_DIR [--size PIXELS] [--rounds R]}
shift
size=512 rounds=3
while (($#)); do
  case $1 in
    --size) size=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    *) echo "media_compare.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
vr=${VOLRENDER:-$root/build/volrender}
[[ -x $vr ]] || { echo "media_compare.sh: no volrender at $vr (scripts/build.sh)" >&2; exit 2; }
command -v vdb_render >/dev/null || { echo "media_compare.sh: vdb_render not found (apt-get install libopenvdb-tools)" >&2; exit 2; }
mkdir -p "$out"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
cpus=$(nproc)

vdb=$out/plume.vdb
"$vr" convert "$root/data/smoke_plume.nrrd" "$vdb" >/dev/null
# The plume's box is [0.5, 95.5] x [0.5, 143.5] x [0.5, 95.5] in its physical world (voxel size 1).
camera=(48,72,-200 48,72,48 40)
absorb=0.1,0.1,0.1 scatter=1.5,1.5,1.5 light=0.3,0.3,0 colour=0.7,0.7,0.7 step=1 shadow_step=3
# vdb_render stops a primary ray once its RGB transmittance's squared length is below -cutoff
# (1e-6): grey here, so once T < sqrt(1e-6 / 3) = 5.77e-4, where --early-termination 0.99942 stops.
vr_flags=(--volume "$vdb" --world physical --classifier media --absorb $absorb --scatter $scatter --ambient 0
  --light-dir $light --light-color $colour --dt $step --shadow-dt $shadow_step --early-termination 0.99942
  --camera-pos "${camera[0]}" --look-at "${camera[1]}" --fov "${camera[2]}" --width "$size" --height "$size")
vdb_flags=(-res "${size}x$size" -translate "${camera[0]}" -lookat "${camera[1]}" -fov "${camera[2]}" -absorb $absorb
  -scatter $scatter -gain 0 -cutoff 1e-6 -light $light,$colour -step $step -shadowstep $shadow_step)

echo "== 1. the image: volrender against vdb_render, ${size}x$size"
"$vr" render "${vr_flags[@]}" --shadows rays --out "$out/volrender.pfm" --quiet
"$vr" render "${vr_flags[@]}" --shadows rays --out "$out/volrender.png" --quiet
# bash's time keyword: wall, user and system seconds of the whole run (load, render, write).
TIMEFORMAT='%R %U %S'
{ time vdb_render "$vdb" "$out/vdb_render.exr" "${vdb_flags[@]}" -cpus "$cpus" -v >"$out/vdb_render.log" 2>&1; } 2>"$out/vdb_render.time"
vdb_render "$vdb" "$out/vdb_render.png" "${vdb_flags[@]}" -cpus "$cpus" >/dev/null 2>&1
"$vr" diff "$out/volrender.pfm" "$out/vdb_render.exr" --out "$out/difference.png" --scale 0.05 | tee "$out/diff.txt"
echo "-- the same with the light volume (--shadows volume) against vdb_render"
"$vr" render "${vr_flags[@]}" --shadows volume --out "$out/volrender_light_volume.pfm" --quiet
"$vr" diff "$out/volrender_light_volume.pfm" "$out/vdb_render.exr" | tee "$out/diff_light_volume.txt"

echo
echo "== 2. speed, ${size}x$size, $cpus thread(s): $("$vr" devices 2>/dev/null | grep -m1 -i 'device' || true)"
vdb_seconds() { grep -m1 -A1 'ray-tracing' "$1" | grep -o 'completed in [0-9.e+-]*' | awk '{print $3}'; }
vdb_s=$(vdb_seconds "$out/vdb_render.log")
read -r vdb_wall vdb_user vdb_sys <"$out/vdb_render.time"
vdb_render "$vdb" "$out/vdb_render_1.exr" "${vdb_flags[@]}" -cpus 1 -v >"$out/vdb_render_1.log" 2>&1
vdb_s1=$(vdb_seconds "$out/vdb_render_1.log")
kernel_ms() {  # flags... -> the minimum ray-march kernel time of one bench run
  "$vr" bench --no-reference --runs 3 --warmup 1 --json "$out/bench.json" "$@" >/dev/null
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['kernels']['ray_march_ms_min'])" "$out/bench.json"
}
declare -A best=()
keep_min() { local k=$1 v=$2; [[ -z ${best[$k]:-} ]] && best[$k]=$v || best[$k]=$(python3 -c "print(min($v, ${best[$k]}))"); }
default=(--width "$size" --height "$size")
for ((r = 0; r < rounds; ++r)); do
  keep_min vdb_media_rays "$(kernel_ms "${vr_flags[@]}" --shadows rays)"
  keep_min vdb_media_volume "$(kernel_ms "${vr_flags[@]}" --shadows volume)"
  keep_min vdb_light_build "$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['kernels']['light_volume_ms'])" "$out/bench.json")"
  keep_min report_rays "$(kernel_ms "${default[@]}" --shadows rays)"
  keep_min media_rays "$(kernel_ms "${default[@]}" --shadows rays --classifier media)"
  keep_min report_none "$(kernel_ms "${default[@]}")"
  keep_min media_none "$(kernel_ms "${default[@]}" --classifier media)"
  keep_min media_volume "$(kernel_ms "${default[@]}" --shadows volume --classifier media)"
  keep_min vdb_media_rays_1 "$(POCL_MAX_PTHREAD_COUNT=1 kernel_ms "${vr_flags[@]}" --shadows rays)"
  keep_min vdb_media_volume_1 "$(POCL_MAX_PTHREAD_COUNT=1 kernel_ms "${vr_flags[@]}" --shadows volume)"
done
{
  printf 'vdb_render -cpus %s ray-tracing: %.1f ms (the whole run: %s s wall, %s s user + %s s system CPU)\n' \
    "$cpus" "$(python3 -c "print($vdb_s * 1000)")" "$vdb_wall" "$vdb_user" "$vdb_sys"
  for k in vdb_media_rays vdb_media_volume; do
    printf 'volrender %-20s %8.1f ms  (%.1fx faster than vdb_render)\n' "$k:" "${best[$k]}" "$(python3 -c "print($vdb_s * 1000 / ${best[$k]})")"
  done
  printf '(the light volume, built once for the volume and light: %.1f ms; a first frame with it %.1fx faster)\n' \
    "${best[vdb_light_build]}" "$(python3 -c "print($vdb_s * 1000 / (${best[vdb_media_volume]} + ${best[vdb_light_build]}))")"
  printf 'one thread each: vdb_render -cpus 1 ray-tracing: %.1f ms\n' "$(python3 -c "print($vdb_s1 * 1000)")"
  for k in vdb_media_rays_1 vdb_media_volume_1; do
    printf 'volrender %-20s %8.1f ms  (%.1fx faster than vdb_render)\n' "$k:" "${best[$k]}" "$(python3 -c "print($vdb_s1 * 1000 / ${best[$k]})")"
  done
  echo "default scene, minimum ray-march kernel ms over $rounds rounds:"
  for k in report_none media_none report_rays media_rays media_volume; do printf '  %-14s %8.1f\n' "$k" "${best[$k]}"; done
  printf 'media / report with shadow rays: %.2fx (goal at most 1.5x)\n' "$(python3 -c "print(${best[media_rays]} / ${best[report_rays]})")"
  printf 'media light volume / media without shadows: %.2fx\n' "$(python3 -c "print(${best[media_volume]} / ${best[media_none]})")"
} | tee "$out/speed.txt"
