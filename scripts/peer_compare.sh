#!/usr/bin/env bash
# Peer comparison with VTK 9.1's vtkFixedPointVolumeRayCastMapper (docs/peer-vtk.md): renders the
# scene data/scenes/vtk_peer.json on the 256-plume with VTK and with volrender, in one run on this
# machine, and writes
#   OUT_DIR/peer_side_by_side.png  VTK | volrender with VTK's colour convention | volrender default
#   OUT_DIR/peer.json              both frame times, their ratio, image differences, the machine
#   OUT_DIR/vtk.json, volrender_bench.json, *.png, plume256.nrrd   the inputs and raw results
#
#   scripts/peer_compare.sh OUT_DIR [--runs N] [--warmup K] [--size N] [--threads T] [--reuse-volume]
#
#   --runs N     timed frames of each renderer (default 10)
#   --warmup K   untimed frames before them (default 2)
#   --size N     plume size: N/2 x N x N/2 voxels (default 256)
#   --threads T  VTK mapper threads (default 2; volrender's OpenCL CPU device uses every core)
#   --reuse-volume  keep OUT_DIR/plumeN.nrrd from an earlier run instead of writing it again
# Environment: VOLRENDER (default build/volrender, built by scripts/build.sh), PYTHON (default
# /usr/bin/python3: Debian's python3-vtk9 is installed for the system Python only).
#
# VTK is a benchmark-only dependency: this script installs python3-vtk9, python3-numpy, xvfb and
# xauth with apt-get when they are missing; scripts/setup.sh does not.
set -euo pipefail

usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit "${1:-2}"; }
die() { echo "peer_compare: $*" >&2; exit 1; }

[[ $# -ge 1 ]] || usage 2
[[ $1 == -h || $1 == --help ]] && usage 0
out=$1
shift
runs=10 warmup=2 size=256 threads=2 reuse=0
while [[ $# -gt 0 ]]; do
  case $1 in
    --runs) runs=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --reuse-volume) reuse=1; shift ;;
    -h|--help) usage 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"  # the scene names its TF relative to the repository root
mkdir -p "$out"
out=$(cd "$out" && pwd)
volrender=${VOLRENDER:-$root/build/volrender}
python=${PYTHON:-/usr/bin/python3}
scene=$root/data/scenes/vtk_peer.json
[[ -x $volrender ]] || die "no volrender at $volrender: run scripts/build.sh or set VOLRENDER"

# --- benchmark-only dependencies, installed only when missing
need=(python3-vtk9 python3-numpy xvfb xauth)
missing=()
for p in "${need[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} > 0)); then
  sudo=""
  [[ $(id -u) -ne 0 ]] && sudo="sudo"
  echo "peer_compare: installing ${missing[*]} (benchmark only)"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

machine_json() {
  "$python" - <<'EOF'
import json, os, subprocess
cpu = ""
for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
    if line.startswith("Model name:"):
        cpu = line.split(":", 1)[1].strip()
print(json.dumps({"nproc": os.cpu_count(), "cpu": cpu, "loadavg": list(os.getloadavg())}))
EOF
}
machine_before=$(machine_json)

# --- the volume: volrender's procedural plume as a float NRRD, read by both renderers
vol=$out/plume$size.nrrd
if ((reuse)) && [[ -s $vol ]]; then
  volume_source="$(head -c 200 "$vol" | sed -n 2p | sed 's/^# //') (reused)"
elif "$volrender" convert --help 2>/dev/null | grep -q -- '--procedural'; then
  "$volrender" convert --procedural "plume:$size" "$vol"
  volume_source="volrender convert --procedural plume:$size"
else
  # `volrender convert` reads files only: write the same plume with the numpy port (bit-identical
  # densities, see docs/peer-vtk.md).
  "$python" scripts/peer_vtk.py --write-plume "$size" "$vol"
  volume_source="scripts/peer_vtk.py --write-plume $size"
fi

# The plume's densities are in [0, 1] as volrender's procedural volume uses them (as stored);
# --range 0,1 keeps them so in both renderers whatever the file's min and max.
range=(--range 0,1)

# --- the scene's TF with its colours taken as they are (VTK's convention), for the middle tile
tf_display=$out/tf_display_values.json
"$python" - "$scene" "$tf_display" <<'EOF'
import json, sys
scene = json.load(open(sys.argv[1]))
tf = json.load(open(scene["tf"]))
tf["color_space"] = "linear"
tf["name"] = tf.get("name", scene["tf"]) + " (display values used as they are, like VTK)"
json.dump(tf, open(sys.argv[2], "w"), indent=2)
EOF

# --- (a) VTK
xvfb-run -a -s "-screen 0 1280x1024x24" "$python" scripts/peer_vtk.py --scene "$scene" --volume "$vol" "${range[@]}" \
  --threads "$threads" --warmup "$warmup" --runs "$runs" --out "$out/vtk.png" --json "$out/vtk.json"

# --- (b) volrender: images, then the frame time
"$volrender" render --scene "$scene" --volume "$vol" "${range[@]}" --out "$out/volrender.png"
"$volrender" render --scene "$scene" --volume "$vol" "${range[@]}" --tf "$tf_display" --gamma 1 --out "$out/volrender_vtk_colours.png"
if "$volrender" bench --help >/dev/null 2>&1; then
  "$volrender" bench --scene "$scene" --volume "$vol" "${range[@]}" --warmup "$warmup" --runs "$runs" --no-reference \
    --json "$out/volrender_bench.json"
  volrender_timing=bench
else
  # TODO: remove this branch once every build has `volrender bench` (it reports frame_ms_median).
  start=$(date +%s%N)
  "$volrender" render --scene "$scene" --volume "$vol" "${range[@]}" --out "$out/volrender_e2e.png"
  end=$(date +%s%N)
  echo "{\"frame_ms_median\": $(((end - start) / 1000000)), \"end_to_end\": true}" > "$out/volrender_bench.json"
  volrender_timing="end-to-end incl. startup/compile (volrender render, one frame)"
fi
machine_after=$(machine_json)

vtk_ms=$("$python" -c 'import json,sys; print("%.0f" % json.load(open(sys.argv[1]))["frame_ms_median"])' "$out/vtk.json")
vr_ms=$("$python" -c 'import json,sys; print("%.0f" % json.load(open(sys.argv[1]))["frame_ms_median"])' "$out/volrender_bench.json")
"$volrender" montage --columns 3 --tile-size 384 --out "$out/peer_side_by_side.png" \
  "$out/vtk.png=VTK fixed-point ${vtk_ms} ms" \
  "$out/volrender_vtk_colours.png=volrender, VTK colours" \
  "$out/volrender.png=volrender default ${vr_ms} ms$([[ $volrender_timing == bench ]] || echo ' e2e')"

# --- peer.json: both frame times and how far the images are apart
"$python" - "$out" "$scene" "$volrender_timing" "$volume_source" "$machine_before" "$machine_after" "$volrender" <<'EOF'
import json, os, subprocess, sys
import numpy as np
import vtk
from vtk.util import numpy_support

out, scene, timing, volume_source, before, after, binary = sys.argv[1:8]

def png(path):
    r = vtk.vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    w, h, _ = img.GetDimensions()
    return numpy_support.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3].astype(float)

def difference(a, b):
    d = np.abs(a - b)
    return {"mean_abs_8bit": float(d.mean()), "p99_abs_8bit": float(np.percentile(d, 99)),
            "max_abs_8bit": int(d.max()), "mean_level_vtk": float(a.mean()), "mean_level_volrender": float(b.mean())}

vtk_run = json.load(open(os.path.join(out, "vtk.json")))
vr_run = json.load(open(os.path.join(out, "volrender_bench.json")))
vtk_img = png(os.path.join(out, "vtk.png"))
version = subprocess.run([binary, "--version"], capture_output=True, text=True).stdout.strip()
git = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
report = {
    "scene": os.path.relpath(scene),
    "volume": volume_source,
    "machine_before": json.loads(before),
    "machine_after": json.loads(after),
    "vtk": {"renderer": "vtkFixedPointVolumeRayCastMapper", "version": vtk_run["vtk_version"],
            "threads": vtk_run["threads"], "frame_ms_median": vtk_run["frame_ms_median"],
            "frame_ms_min": vtk_run["frame_ms_min"], "first_frame_ms": vtk_run["first_frame_ms"],
            "runs": vtk_run["runs"], "warmup": vtk_run["warmup"], "details": "vtk.json"},
    "volrender": {"timing": timing, "binary": binary, "version": version, "repository_head_at_run": git,
                  "device": vr_run.get("device"),
                  "frame_ms_median": vr_run["frame_ms_median"], "frame_ms_min": vr_run.get("frame_ms_min"),
                  "ray_march_ms_median": (vr_run.get("kernels") or {}).get("ray_march_ms_median"),
                  "runs": vr_run.get("runs"), "warmup": vr_run.get("warmup"), "details": "volrender_bench.json"},
    "volrender_over_vtk": vr_run["frame_ms_median"] / vtk_run["frame_ms_median"],
    "goal": "volrender < VTK (required), <= 0.5 x VTK (goal)",
    "image_difference": {
        "vtk_vs_volrender_vtk_colours": difference(vtk_img, png(os.path.join(out, "volrender_vtk_colours.png"))),
        "vtk_vs_volrender_default": difference(vtk_img, png(os.path.join(out, "volrender.png"))),
    },
    "images": {"side_by_side": "peer_side_by_side.png", "vtk": "vtk.png",
               "volrender_vtk_colours": "volrender_vtk_colours.png (TF colours as they are, --gamma 1)",
               "volrender_default": "volrender.png (sRGB TF decoded to linear, --gamma 2.2)"},
}
with open(os.path.join(out, "peer.json"), "w") as f:
    json.dump(report, f, indent=2)
    f.write("\n")
v, r = report["vtk"], report["volrender"]
print("peer: VTK %s median %.1f ms (min %.1f), volrender median %.1f ms (min %s) [%s]: volrender/VTK = %.2f"
      % (v["version"], v["frame_ms_median"], v["frame_ms_min"], r["frame_ms_median"],
         "%.1f" % r["frame_ms_min"] if r["frame_ms_min"] is not None else "-", timing, report["volrender_over_vtk"]))
print("wrote %s/peer.json and %s/peer_side_by_side.png" % (out, out))
EOF
