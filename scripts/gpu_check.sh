#!/usr/bin/env bash
# The GPU check in two steps, for a machine with a GPU but no compiler packages or registry:
#   scripts/gpu_check.sh bundle        here: a Release build of volrender and vr_tests, with the
#                                      shared libraries they need that a bare machine may lack
#                                      (the OpenCL ICD loader, nettle, zlib), into .gpu/
#   scripts/gpu_check.sh run [OUT]     there, from the repository root with .gpu/ beside it:
#                                      registers the driver's OpenCL library with the ICD loader,
#                                      lists the devices, runs every [device] test on the default
#                                      device (the first GPU) and times the benchmark variants
#                                      that decide buffers or images and stored or on-the-fly
#                                      gradients, and runs `volrender check` (every device of
#                                      every platform against the reference: check.txt,
#                                      check.json), and brick against dense storage speed
#                                      (scripts/bench_storage.sh, storage/). Logs, bench JSON
#                                      and summary.txt go to OUT (default $OUT, else gpu-out/).
# The tests read data files through the source path compiled into vr_tests, so both steps use
# the fixed paths below: the build sees the repository as $src and is made in $bin, and `run`
# recreates both on the other machine.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
src=/tmp/volrender-gpu-src
bin=/tmp/volrender-gpu-build
bundle=$root/.gpu

case "${1:-}" in
bundle)
  ln -sfn "$root" "$src"
  cmake -S "$src" -B "$bin" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$bin" -j"$(nproc)" --target volrender vr_tests
  rm -rf "$bundle"
  mkdir -p "$bundle/bin" "$bundle/lib"
  cp "$bin/volrender" "$bin/vr_tests" "$bundle/bin/"
  # Only the libraries a bare machine may lack; libc and libstdc++ there are the system's own.
  for lib in libOpenCL.so.1 libnettle.so.8 libz.so.1; do
    path=$(ldd "$bin/volrender" "$bin/vr_tests" | awk -v l="$lib" '$1 == l && $3 != "not" { print $3; exit }')
    [[ -n "$path" ]] || { echo "gpu_check: ldd finds no $lib for volrender / vr_tests" >&2; exit 1; }
    cp -L "$path" "$bundle/lib/"
  done
  du -sh "$bundle"
  echo "carry .gpu (it is git-ignored) and run: bash scripts/gpu_check.sh run"
  ;;
run)
  out=${2:-${OUT:-$root/gpu-out}}
  mkdir -p "$out"
  rm -f "$out"/devices.txt "$out"/tests.txt "$out"/check.txt "$out"/check.json "$out"/bench_*.json "$out"/bench_*.txt "$out"/summary.txt  # no stale figures
  rm -rf "$out/storage"
  [[ -x "$bundle/bin/volrender" ]] || { echo "gpu_check: no bundle; run 'scripts/gpu_check.sh bundle' first" >&2; exit 1; }
  ln -sfn "$root" "$src"
  mkdir -p "$bin"
  cp "$bundle/bin/volrender" "$bundle/bin/vr_tests" "$bin/"
  export LD_LIBRARY_PATH=$bundle/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
  # NVIDIA's driver ships its OpenCL implementation as libnvidia-opencl.so.1 but the image may
  # have no /etc/OpenCL/vendors entry for it: register it for the ICD loader in a folder of ours.
  icd=$(find /usr/local/nvidia /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib -maxdepth 3 \
          -name 'libnvidia-opencl.so.1' 2>/dev/null | head -1 || true)
  if [[ -n "$icd" ]]; then
    mkdir -p "$bundle/vendors"
    echo "$icd" >"$bundle/vendors/nvidia.icd"
    export OCL_ICD_VENDORS=$bundle/vendors
    # Its own dependencies (libcuda.so.1, ...) sit beside it, maybe outside the loader's paths.
    export LD_LIBRARY_PATH=$LD_LIBRARY_PATH:$(dirname "$icd")
    echo "gpu_check: NVIDIA OpenCL library $icd"
  else
    echo "gpu_check: no libnvidia-opencl.so.1; using the system's OpenCL vendors"
  fi
  vr=$bin/volrender
  export POCL_CACHE_DIR=$bin/pocl-cache  # used only if the device is PoCL's
  status=0
  "$vr" devices | tee "$out/devices.txt" || status=1
  # Catch2 2: every test tagged [device], on the default device (the first GPU); the one that
  # shrinks PoCL's device through POCL_MEMORY_LIMIT ([pocl]) only where PoCL is installed.
  spec="[device]"
  grep -q "Portable Computing Language" "$out/devices.txt" || spec="[device]~[pocl]"
  echo "gpu_check: vr_tests \"$spec\""
  (cd "$bin" && ./vr_tests "$spec" --reporter compact --durations yes) >"$out/tests.txt" 2>&1 || status=1
  tail -n 3 "$out/tests.txt"
  # The device-agreement table: every scene of `check` on every device, against the reference.
  "$vr" check --json "$out/check.json" >"$out/check.txt" 2>&1 || status=1
  tail -n 1 "$out/check.txt"

  # One warm-up frame compiles the kernels; medians over 9 frames.
  bench() {  # name flags...
    local name=$1
    shift
    "$vr" bench --runs 9 --warmup 2 --json "$out/bench_$name.json" "$@" >"$out/bench_$name.txt" 2>&1 || {
      echo "bench $name failed: $(tail -n 1 "$out/bench_$name.txt")"
      status=1
    }
  }
  bench default
  bench default_image --density-fetch image
  bench default_buffer --density-fetch buffer
  bench default_on_the_fly --gradients on-the-fly
  bench light_volume --shadows volume --light-offset 5,0,0
  bench shadow_rays --shadows rays --light-offset 5,0,0 --no-reference
  bench peer --scene data/scenes/vtk_peer.json --procedural plume:256 --no-reference
  bench peer_image --scene data/scenes/vtk_peer.json --procedural plume:256 --density-fetch image --no-reference
  bench big --procedural plume:512 --width 1024 --height 1024 --no-reference
  # Brick against dense storage (issue 14's speed goal: locality): alternated rounds, storage/.
  VOLRENDER=$vr SIZES="128 512" ROUNDS=3 WIDTH=512 HEIGHT=512 bash "$root/scripts/bench_storage.sh" "$out/storage" ||
    status=1
  python3 - "$out" <<'PY' | tee "$out/summary.txt"
import glob, json, os, sys
print(f"{'run':<20} {'device':<28} {'fetch':<7} {'gradients':<11} {'storage':<7} {'frame med/min ms':>17} {'kernel ms':>10} {'Msamples/s':>11} {'vs ref':>7}")
for path in sorted(glob.glob(os.path.join(sys.argv[1], "bench_*.json"))):
    j = json.load(open(path))
    name = os.path.basename(path)[6:-5]
    sp = j.get("speedup_vs_reference")
    print(f"{name:<20} {j['device'][:28]:<28} {j['density_fetch']:<7} {j['gradients']:<11} {j['storage']:<7} "
          f"{j['frame_ms_median']:>8.2f}/{j['frame_ms_min']:<8.2f} {j['kernels']['ray_march_ms_median']:>10.2f} "
          f"{j['samples_per_second'] * 1e-6:>11.1f} {'' if sp is None else f'{sp:.1f}x':>7}")
PY
  exit $status
  ;;
*)
  sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
  ;;
esac
