#!/usr/bin/env bash
# Renders `volrender check`'s scene set (host/app/cmd_check.cpp, kScenes: every kernel path) on
# the device and with the reference, and the one-process MPI modes (volrender-mpi -np 1:
# --distribute bricks in every blend mode, which builds the kernels with VR_MODE_BRICK, and
# --distribute frames), with two builds, and compares the outputs byte for byte (float32 PFM over
# a background that is not black, so opacity shows too). For a refactor that must not change an
# image.
#   scripts/same_images.sh OLD_BUILD [NEW_BUILD]   (NEW_BUILD: build/)
#   OLD_KERNELS=DIR: the old build's kernels from DIR (VOLRENDER_KERNEL_DIR) instead of its own
# Prints one line per image and "same_images: N same, M differ"; exits 1 if any differ.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
old=${1:?usage: same_images.sh OLD_BUILD [NEW_BUILD]}
new=${2:-$root/build}
work=$(mktemp -d "${TMPDIR:-/tmp}/vr_same.XXXXXX")
trap 'rm -rf "$work"' EXIT
export VOLRENDER_CACHE_DIR=off POCL_CACHE_DIR=$work/pocl

tf="--procedural marschner-lobb:24 --colormap magma --opacity-points 0:0,0.2:0,0.6:0.3,1:0.6"
scenes=(
  "trilinear-forward|--procedural plume:32"
  "trilinear-backward|--procedural plume:32 --composite backward"
  "nearest-forward|--procedural plume:32 --interp nearest"
  "nearest-backward|--procedural plume:32 --interp nearest --composite backward"
  "shadow-rays|--procedural plume:32 --shadows rays --light-offset 5,0,0"
  "light-volume|--procedural plume:32 --shadows volume --light-offset 5,0,0"
  "tf|$tf --headlight --shadows rays"
  "tf-gradient-opacity|$tf --gradient-opacity --one-sided --composite backward"
  "mip|$tf --blend mip"
  "minip|$tf --blend minip"
  "average|$tf --blend average"
  "isosurface|$tf --blend isosurface --iso 0.5 --headlight"
  "orthographic|$tf --projection orthographic --azimuth 30 --elevation 15"
  "jitter|--procedural plume:32 --jitter --frame 3"
  "clip|$tf --clip x:0.2:0.8 --clip z:0.1:0.7 --shadows rays"
  "on-the-fly|--procedural plume:32 --gradients on-the-fly --shadows rays --light-offset 5,0,0"
  "on-the-fly-tf|$tf --gradients on-the-fly --interp nearest --gradient-opacity"
  "image-fetch|--procedural plume:32 --density-fetch image --shadows rays --light-offset 5,0,0"
  "bricks-stored|--procedural plume:32 --storage bricks --gradients stored"
  "bricks-on-the-fly|$tf --storage bricks --gradients on-the-fly"
  "depth|$tf --depth-threshold 0.3"
)
size=(--width 48 --height 40)

# run WHICH ARGS...: the old or the new build's volrender.
run() {
  local which=$1
  shift
  if [[ $which == old ]]; then
    VOLRENDER_KERNEL_DIR=${OLD_KERNELS:-} "$old/volrender" "$@"
  else
    "$new/volrender" "$@"
  fi
}
run_mpi() {
  local which=$1 exe=$new/volrender-mpi
  shift
  if [[ $which == old ]]; then exe=$old/volrender-mpi; fi
  VOLRENDER_KERNEL_DIR=$([[ $which == old ]] && echo "${OLD_KERNELS:-}") \
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none \
    mpiexec -q --oversubscribe -np 1 "$exe" "$@"
}

same=0 differ=0
compare() {  # NAME FILE_A FILE_B
  if cmp -s "$2" "$3"; then
    same=$((same + 1))
    echo "same    $1"
  else
    differ=$((differ + 1))
    echo "DIFFER  $1"
  fi
}

for entry in "${scenes[@]}"; do
  name=${entry%%|*}
  read -r -a flags <<<"${entry#*|}"
  extra=()
  if [[ $name == depth ]]; then extra=(--depth "$work/depth.WHICH.pfm"); fi
  for backend in opencl reference; do
    if [[ $backend == reference && $name == bricks-* ]]; then continue; fi
    for which in old new; do
      e=("${extra[@]/WHICH/$which.$backend}")
      run "$which" render "${size[@]}" "${flags[@]}" --backend "$backend" "${e[@]}" --background 0.25,0.5,0.75 \
        --out "$work/$name.$backend.$which.pfm"
    done
    compare "$name ($backend)" "$work/$name.$backend.old.pfm" "$work/$name.$backend.new.pfm"
    if [[ $name == depth ]]; then
      compare "$name ($backend, --depth)" "$work/depth.old.$backend.pfm" "$work/depth.new.$backend.pfm"
    fi
  done
done

if [[ -x $new/volrender-mpi && -x $old/volrender-mpi ]] && command -v mpiexec >/dev/null; then
  iron=$root/data/derived/ironProt_68x68x68.a5.bin
  for blend in composite mip minip average isosurface; do
    for which in old new; do
      run_mpi "$which" render --distribute bricks --volume "$iron" --blend "$blend" --iso 0.3 --width 64 --height 64 \
        --backend opencl --out "$work/mpi-bricks-$blend.$which.pfm" 2>/dev/null
    done
    compare "volrender-mpi -np 1 --distribute bricks --blend $blend" "$work/mpi-bricks-$blend.old.pfm" \
      "$work/mpi-bricks-$blend.new.pfm"
  done
  for which in old new; do
    mkdir -p "$work/frames.$which"
    run_mpi "$which" render --distribute frames --volume "$iron" --frames 2 --width 48 --height 48 --backend opencl \
      --out "$work/frames.$which/t.png"
  done
  for f in t_0000.png t_0001.png; do
    compare "volrender-mpi -np 1 --distribute frames $f" "$work/frames.old/$f" "$work/frames.new/$f"
  done
else
  echo "same_images: no volrender-mpi (or mpiexec) in both builds: MPI modes not compared"
fi
echo "same_images: $same same, $differ differ"
((differ == 0))
