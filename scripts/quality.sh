#!/usr/bin/env bash
# Image quality against the sampling step, post-classified and pre-integrated (--preintegrate):
# for each scene a ground truth by the reference at dt/16 (post-classified), then device frames
# at dt, 2dt, 4dt and 8dt both ways, their RMSE against it (linear RGB composited over black, the
# PFM's three channels), and the frame time of each from `volrender bench` (minimum kernel time
# over alternating rounds). Scenes: ironProt with an opacity spike 0.01 wide, carotid with a thin
# colour band (data/tf/thin_band.json), and the VTK peer scene (data/scenes/vtk_peer.json) on a
# 128 plume. Writes OUT_DIR/quality.json, OUT_DIR/quality.svg (RMSE against frame time) and
# prints a table; the goal (docs/performance.md): pre-integrated at 4dt no worse than
# post-classified at dt, in at most 0.4x its frame time.
#   scripts/quality.sh OUT_DIR [--size PIXELS] [--bench-size PIXELS] [--rounds R] [--scenes a,b,...]
# --size: the frames compared (default 128); --bench-size: the timed frames (default 512, where a
# frame's fixed costs do not hide the sampling's).
# Environment: VOLRENDER (default build/volrender).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:?usage: scripts/quality.sh OUT_DIR [--size PIXELS] [--rounds R] [--scenes iron,carotid,peer]}
shift
size=128 bench_size=512 rounds=3 only=iron,carotid,peer
while (($#)); do
  case $1 in
    --size) size=$2; shift 2 ;;
    --bench-size) bench_size=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --scenes) only=$2; shift 2 ;;
    *) echo "quality.sh: unknown option $1" >&2; exit 2 ;;
  esac
done
vr=${VOLRENDER:-$root/build/volrender}
[[ -x $vr ]] || { echo "quality.sh: no volrender at $vr (scripts/build.sh)" >&2; exit 2; }
mkdir -p "$out"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}

# name|dt|flags
scenes=(
  "iron|0.005|--volume $root/data/derived/ironProt_68x68x68.a5.bin --colormap viridis --opacity-points 0:0,0.295:0,0.3:0.8,0.305:0,1:0 --headlight --azimuth 30 --elevation 20"
  "carotid|0.005|--volume $root/data/derived/carotid_76x49x45.a5.bin --tf $root/data/tf/thin_band.json --headlight --azimuth 40 --elevation 25"
  "peer|0.005|--scene $root/data/scenes/vtk_peer.json --procedural plume:128"
)
steps=(1 2 4 8)
results=$out/quality.tsv
: >"$results"
for entry in "${scenes[@]}"; do
  IFS='|' read -r name dt flags <<<"$entry"
  [[ ",$only," == *",$name,"* ]] || continue
  read -r -a f <<<"$flags"
  shot=(--width "$size" --height "$size")
  echo "quality.sh: $name: ground truth (reference, dt $dt/16)"
  truth_dt=$(awk -v d="$dt" 'BEGIN { printf "%.9g", d / 16 }')
  "$vr" render "${f[@]}" "${shot[@]}" --backend reference --dt "$truth_dt" --out "$out/$name.truth.pfm"
  for m in "${steps[@]}"; do
    step=$(awk -v d="$dt" -v m="$m" 'BEGIN { printf "%.9g", d * m }')
    for mode in post pre; do
      extra=()
      [[ $mode == pre ]] && extra=(--preintegrate)
      "$vr" render "${f[@]}" "${shot[@]}" --dt "$step" "${extra[@]}" --out "$out/$name.$mode.$m.pfm"
    done
  done
  # Frame times: every (mode, step) once a round, rounds alternating, the minimum kept.
  for ((r = 0; r < rounds; r++)); do
    for m in "${steps[@]}"; do
      step=$(awk -v d="$dt" -v m="$m" 'BEGIN { printf "%.9g", d * m }')
      for mode in post pre; do
        extra=()
        [[ $mode == pre ]] && extra=(--preintegrate)
        "$vr" bench "${f[@]}" --width "$bench_size" --height "$bench_size" --dt "$step" "${extra[@]}" \
          --no-reference --runs 5 --warmup 1 \
          --json "$out/$name.$mode.$m.bench$r.json" >/dev/null
      done
    done
  done
  printf '%s\t%s\n' "$name" "$dt" >>"$results"
done

python3 - "$out" "$results" "${steps[@]}" <<'PY'
import json, math, struct, sys
out, results, steps = sys.argv[1], sys.argv[2], [int(s) for s in sys.argv[3:]]

def read_pfm(path):
    with open(path, "rb") as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        n = w * h * (3 if kind == b"PF" else 1)
        data = struct.unpack(("<" if scale < 0 else ">") + "%df" % n, f.read(4 * n))
    return data

def rmse(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(a))

def frame_ms(name, mode, m):
    best = math.inf
    r = 0
    while True:
        try:
            with open("%s/%s.%s.%d.bench%d.json" % (out, name, mode, m, r)) as f:
                best = min(best, json.load(f)["kernels"]["ray_march_ms_min"])
        except FileNotFoundError:
            return best
        r += 1

report = {}
for line in open(results):
    name, dt = line.split()
    truth = read_pfm("%s/%s.truth.pfm" % (out, name))
    rows = []
    for m in steps:
        for mode in ("post", "pre"):
            rows.append({"mode": mode, "step": m, "dt": float(dt) * m,
                         "rmse": rmse(read_pfm("%s/%s.%s.%d.pfm" % (out, name, mode, m)), truth),
                         "ray_march_ms_min": frame_ms(name, mode, m)})
    post1 = next(r for r in rows if r["mode"] == "post" and r["step"] == 1)
    pre4 = next(r for r in rows if r["mode"] == "pre" and r["step"] == 4)
    report[name] = {"dt": float(dt), "rows": rows,
                    "goal_rmse": pre4["rmse"] <= post1["rmse"],
                    "time_ratio_pre4_post1": pre4["ray_march_ms_min"] / post1["ray_march_ms_min"],
                    "goal_time": pre4["ray_march_ms_min"] <= 0.4 * post1["ray_march_ms_min"]}
    print("%s (dt %s): step  post RMSE   pre RMSE   post ms    pre ms" % (name, dt))
    for m in steps:
        p = next(r for r in rows if r["mode"] == "post" and r["step"] == m)
        q = next(r for r in rows if r["mode"] == "pre" and r["step"] == m)
        print("  %2dx  %10.6f %10.6f %9.2f %9.2f" % (m, p["rmse"], q["rmse"], p["ray_march_ms_min"], q["ray_march_ms_min"]))
    print("  pre-integrated at 4dt: RMSE %s post-classified at dt (%.6f vs %.6f); time %.2fx" % (
        "<=" if report[name]["goal_rmse"] else ">", pre4["rmse"], post1["rmse"], report[name]["time_ratio_pre4_post1"]))
with open(out + "/quality.json", "w") as f:
    json.dump(report, f, indent=2)

# RMSE against frame time, one panel per scene, log-log, as SVG (no plotting library needed).
W, H, pad = 300, 220, 45
svg = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif" font-size="11">' % (W * len(report), H + 20)]
for i, (name, r) in enumerate(report.items()):
    x0 = i * W
    pts = [(row["ray_march_ms_min"], row["rmse"], row["mode"], row["step"]) for row in r["rows"] if row["rmse"] > 0]
    lx = [math.log10(p[0]) for p in pts]; ly = [math.log10(p[1]) for p in pts]
    ax, bx, ay, by = min(lx), max(lx) + 1e-9, min(ly), max(ly) + 1e-9
    X = lambda v: x0 + pad + (math.log10(v) - ax) / (bx - ax) * (W - 2 * pad)
    Y = lambda v: H - pad + 20 - (math.log10(v) - ay) / (by - ay) * (H - 2 * pad)
    svg.append('<text x="%d" y="14">%s</text>' % (x0 + pad, name))
    svg.append('<rect x="%d" y="%d" width="%d" height="%d" fill="none" stroke="#888"/>' % (x0 + pad, pad - 20, W - 2 * pad, H - 2 * pad + 20))
    svg.append('<text x="%d" y="%d">ray-march ms (log)</text>' % (x0 + pad, H + 12))
    svg.append('<text x="%d" y="%d" transform="rotate(-90 %d %d)">RMSE (log)</text>' % (x0 + 12, H - pad, x0 + 12, H - pad))
    for mode, colour in (("post", "#d62728"), ("pre", "#1f77b4")):
        line = sorted((p for p in pts if p[2] == mode), key=lambda p: p[0])
        svg.append('<polyline fill="none" stroke="%s" points="%s"/>' % (colour, " ".join("%.1f,%.1f" % (X(p[0]), Y(p[1])) for p in line)))
        for p in line:
            svg.append('<circle cx="%.1f" cy="%.1f" r="3" fill="%s"/><text x="%.1f" y="%.1f" fill="%s">%dx</text>' % (
                X(p[0]), Y(p[1]), colour, X(p[0]) + 4, Y(p[1]) - 4, colour, p[3]))
    svg.append('<text x="%d" y="%d" fill="#d62728">post-classified</text><text x="%d" y="%d" fill="#1f77b4">pre-integrated</text>' % (
        x0 + W - pad - 90, pad - 8, x0 + W - pad - 90, pad + 4))
svg.append("</svg>")
with open(out + "/quality.svg", "w") as f:
    f.write("\n".join(svg))
print("quality.sh: wrote %s/quality.json and %s/quality.svg" % (out, out))
PY
