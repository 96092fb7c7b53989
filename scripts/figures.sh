#!/usr/bin/env bash
# Reproduces the report's figure set on the default scene (the simulated smoke plume) into one folder:
# forward/backward x trilinear/nearest, shadows off/on with the light offset (5,0,0), their
# difference, and a captioned contact sheet of all of them.
#   scripts/figures.sh [OUT_DIR] [extra render flags...]     (default OUT_DIR: figures/)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/figures}
shift || true
vr=${VOLRENDER:-$root/build/volrender}
[[ -x "$vr" ]] || { echo "figures: build first (scripts/build.sh); $vr not found" >&2; exit 1; }
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
mkdir -p "$out"

render() {  # name, flags...
  local name=$1
  shift
  "$vr" render "$@" "${extra[@]}" --out "$out/$name.png"
  "$vr" render "$@" "${extra[@]}" --out "$out/$name.pfm"
}
extra=("$@")
# Early termination off, so forward and backward visit the same samples and must agree.
render fig1_forward_trilinear --composite forward --interp trilinear --early-termination 1
render fig2_forward_nearest --composite forward --interp nearest --early-termination 1
render fig3_backward_trilinear --composite backward --interp trilinear
render fig4_backward_nearest --composite backward --interp nearest
render fig5_no_shadow --light-offset 5,0,0
render fig6_shadow --light-offset 5,0,0 --shadows rays
"$vr" diff "$out/fig5_no_shadow.pfm" "$out/fig6_shadow.pfm" --out "$out/fig7_shadow_difference.png" --scale 0.15 \
  >"$out/fig7_shadow_difference.txt"
"$vr" diff "$out/fig1_forward_trilinear.pfm" "$out/fig3_backward_trilinear.pfm" >"$out/forward_vs_backward.txt"

"$vr" montage --out "$out/contact_sheet.png" --columns 4 --tile-size 320 \
  "$out/fig1_forward_trilinear.png=1 forward, trilinear" \
  "$out/fig2_forward_nearest.png=2 forward, nearest" \
  "$out/fig3_backward_trilinear.png=3 backward, trilinear" \
  "$out/fig4_backward_nearest.png=4 backward, nearest" \
  "$out/fig5_no_shadow.png=5 light +5x, no shadow" \
  "$out/fig6_shadow.png=6 light +5x, shadow rays" \
  "$out/fig7_shadow_difference.png=7 |5 - 6|, full scale 0.15"
# Outputs for pipelines: the default scene's turntable as a video (48 frames, 2 s at 24 fps), and
# an EXR's depth beside its colour (ironProt with a TF: with the report's classifier almost no
# ray of the default scene reaches --depth-threshold).
"$vr" render --frames 48 --orbit 360 --width 256 --height 256 --crf 23 "${extra[@]}" --out "$out/turntable.mp4"
iron=(--volume "$root/data/vtk-data/ironProt.vtk" --colormap inferno --opacity-points 0:0,0.2:0,0.5:0.05,1:0.6
      --headlight --azimuth 30 --elevation 20 --width 256 --height 256)
"$vr" render "${iron[@]}" "${extra[@]}" --out "$out/depth_colour.png"
"$vr" render "${iron[@]}" "${extra[@]}" --out "$out/depth.exr" --depth "$out/depth.pfm"  # Z = the PFM
python3 "$root/scripts/depth_preview.py" "$out/depth.pfm" "$out/depth.png"
"$vr" montage --out "$out/exr_depth.png" --columns 2 --tile-size 256 \
  "$out/depth_colour.png=colour" "$out/depth.png=depth Z (near = white)"

echo "figures: wrote $out (contact_sheet.png); forward vs backward:"
cat "$out/forward_vs_backward.txt"

