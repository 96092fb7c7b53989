#!/usr/bin/env bash
# Runs every kernel of volrender (gradient pass; the smoke solver; the ray marcher in every compiled
# mode the build has) on small scenes under Oclgrind with its API, memory, data-race and uninitialised-value
# checks, and fails on any report (Oclgrind 21.10 itself exits 0 after reporting: its log is read).
#   scripts/oclgrind.sh BUILD_DIR      (BUILD_DIR holds the volrender executable; logs go to BUILD_DIR/oclgrind/)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:?usage: scripts/oclgrind.sh BUILD_DIR}" && pwd)
exe=$build/volrender
[[ -x "$exe" ]] || { echo "oclgrind.sh: no volrender in $build (build it first)" >&2; exit 2; }
command -v oclgrind >/dev/null || { echo "oclgrind.sh: oclgrind not found (scripts/setup.sh --test installs it)" >&2; exit 2; }

logs=$build/oclgrind
out=$(mktemp -d "${TMPDIR:-/tmp}/vr_oclgrind.XXXXXX")
trap 'rm -rf "$out"' EXIT
rm -rf "$logs"
mkdir -p "$logs"
# Under Oclgrind the only platform is the simulator: a selection meant for real devices would fail.
unset VOLRENDER_PLATFORM VOLRENDER_DEVICE
# Every run compiles from source, so the simulator checks the kernels as built, never a binary
# cached by an earlier run.
export VOLRENDER_CACHE_DIR=off
# Kernels are built unoptimised (-cl-opt-disable): Oclgrind 21.10's uninitialised-value plugin
# crashes (SIGSEGV in Uninitialized::instructionExecuted) on the optimised ray marcher, and reports
# the undefined 4th lane that optimisation gives float3 values as uninitialised (Oclgrind issue 126).
checks=(--check-api --data-races --uninitialized --build-options -cl-opt-disable)

bucky=$root/data/derived/bucky_32x32x32.a5.bin
commands=(
  "info --procedural sphere:9"
  "info --procedural plume:10"
  "info --procedural marschner-lobb:7"
  "slice --procedural plume:10 --out $out/plume.png"
  "info --volume $bucky"
  "slice --volume $bucky --out $out/bucky.png"
)
# The smoke solver's kernels (every one runs in a step) on an 8x12x8 grid, written as uint8 too.
if "$exe" simulate --help >/dev/null 2>&1; then
  commands+=("simulate --dims 8,12,8 --steps 2 --every 1 --pressure-iterations 3 --emit-radius 2 --out $out/smoke.nrrd"
             "simulate --dims 9,6,7 --steps 1 --pressure-iterations 2 --emit-radius 3 --emit-height 2 --dtype uint8 --out $out/smoke.nrrd")
fi
# The ray marcher compiles one kernel per mode combination: run each mode the build has (a mode
# whose flag is not in `render --help` yet is left out, so this works while the renderer grows).
# A coarse step (--dt 0.02) keeps Oclgrind fast without changing which code runs.
if render_help=$("$exe" render --help 2>/dev/null); then
  has() { [[ "$render_help" == *"$1"* ]]; }
  scene="render --procedural sphere:12 --width 16 --height 12"
  has "--dt " && scene+=" --dt 0.02"
  for interp in nearest trilinear; do
    for composite in forward backward; do
      for shadows in none rays; do
        commands+=("$scene --interp $interp --composite $composite --shadows $shadows --out $out/r.pfm")
      done
    done
  done
  # A 4^3 light grid: from the 65th cell on, Oclgrind 21.10 takes every light-volume cell that
  # build_light_volume wrote as uninitialised when render_image reads it (even cells written with
  # constants; PoCL's results match the reference), so larger grids only show that false report.
  has "--light-volume-size" && commands+=("$scene --shadows volume --light-volume-size 4 --out $out/r.pfm"
                                          "$scene --shadows volume --light-volume-size 4 --interp nearest --composite backward --out $out/r.pfm")
  # Gradients from the density (interior fast path and clamped border path; max-norm kernel).
  has "--gradients" && commands+=("$scene --gradients on-the-fly --out $out/r.pfm"
                                  "$scene --gradients on-the-fly --interp nearest --colormap viridis --out $out/r.pfm"
                                  "$scene --gradients on-the-fly --blend isosurface --out $out/r.pfm")
  # Densities from a 3-D image through the sampler (the path GPUs take by default). Oclgrind
  # 21.10's uninitialised-value plugin does not follow image contents, so it flags every
  # read_imagef result (the same runs give the buffer path's image to 6e-8): these run with the
  # API, memory and race checks only.
  has "--density-fetch" && commands+=("$scene --density-fetch image --out $out/r.pfm"
                                      "$scene --density-fetch image --interp nearest --blend mip --out $out/r.pfm")
  # Brick storage (VR_MODE_STORAGE): the atlas builders of both gradient layouts and the ray
  # marcher's brick fetches, shadow rays and the light volume included. The renders run with the
  # API, memory and race checks only: Oclgrind 21.10 takes the atlas that fill_brick_slab wrote
  # as uninitialised when render_image reads it (as with the light volume above); with the atlas
  # read back to the host and written again, the same runs report nothing.
  has "--storage" && commands+=("info --procedural plume:10 --storage bricks"
                                "$scene --storage bricks --shadows rays --out $out/r.pfm"
                                "$scene --storage bricks --gradients on-the-fly --interp nearest --out $out/r.pfm"
                                "$scene --storage bricks --gradients on-the-fly --composite backward --out $out/r.pfm"
                                "$scene --storage bricks --shadows volume --light-volume-size 4 --blend isosurface --out $out/r.pfm")
  has "--no-empty-space-skipping" && commands+=("$scene --no-empty-space-skipping --out $out/r.pfm")
  has "--colormap" && commands+=("$scene --colormap viridis --out $out/r.png"
                                 "$scene --colormap gray --composite backward --shadows rays --out $out/r.pfm")
  has "--gradient-opacity" && commands+=("$scene --colormap magma --gradient-opacity --no-shading --out $out/r.pfm")
  # Pre-integrated classification (VR_MODE_PREINTEGRATE): the table lookup, the partial end
  # segments, both orders, jitter, the depth and the leaps past empty cubes.
  has "--preintegrate" && commands+=("$scene --colormap magma --opacity-points 0:0,0.4:0,0.5:0.8,1:0.3 --preintegrate --jitter --out $out/r.exr"
                                     "$scene --colormap viridis --preintegrate --composite backward --shadows rays --gradient-opacity --out $out/r.pfm")
  # Participating media (march_media.cl): shadow rays to a directional light, the light volume
  # of optical depths, backward with a phase.
  has "--absorb" && commands+=(
    "$scene --classifier media --shadows rays --light-dir 1,1,0.3 --out $out/r.pfm"
    "$scene --classifier media --shadows volume --light-volume-size 4 --phase-g 0.5 --composite backward --out $out/r.pfm"
    "$scene --classifier media --interp nearest --jitter --early-termination 0.9 --out $out/r.exr")
  if has "--blend"; then
    for blend in mip minip average isosurface; do commands+=("$scene --blend $blend --out $out/r.pfm"); done
  fi
  has "--projection" && commands+=("$scene --projection orthographic --out $out/r.pfm")
  has "--jitter" && has "--clip" && commands+=("$scene --jitter --frame 3 --clip x:0.2:0.8 --out $out/r.png")
  # VR_MODE_DEPTH: the depth buffer in every blend mode (an .exr carries it as Z).
  if has "--depth-threshold"; then
    commands+=("$scene --out $out/r.exr" "$scene --colormap viridis --density-fetch image --out $out/r.pfm --depth $out/d.pfm")
    for blend in mip minip average isosurface; do commands+=("$scene --blend $blend --out $out/r.exr"); done
  fi
  # Sort-last bricks (VR_MODE_BRICK, classify_projection): volrender-mpi as one MPI process
  # (a singleton, no mpirun), which renders its one brick through the brick kernels.
  if [[ -x "$build/volrender-mpi" ]]; then
    bricks="render --distribute bricks --volume $bucky --width 16 --height 12 --dt 0.02"
    commands+=("mpi:$bricks --out $out/b.pfm" "mpi:$bricks --blend average --out $out/b.pfm"
               "mpi:$bricks --blend isosurface --composite backward --out $out/b.pfm")
  fi
else
  echo "oclgrind: no 'volrender render' in this build: gradient kernels only"
fi

fail=0
n=0
start=$SECONDS
# 1. A canary: an out-of-bounds write planted in a copy of the kernels must be reported, or the
#    checks below prove nothing (wrong preload, log not written, flags ignored).
canary=$out/kernels
cp -r "$root/kernels" "$canary"
perl -0pi -e 's/(__kernel void compute_gradients\([^{]*\{)/$1\n  if (get_global_id(0) == 0) ((__global float*)gradient_density)[4 * get_global_size(0) * get_global_size(1) * get_global_size(2)] = 1.0f;/' "$canary/gradient.cl"
VOLRENDER_KERNEL_DIR=$canary oclgrind "${checks[@]}" --log "$logs/canary.log" "$exe" info --procedural sphere:9 >/dev/null 2>&1 || true
if ! grep -q "Invalid write" "$logs/canary.log" 2>/dev/null; then
  echo "oclgrind: FAIL: the planted out-of-bounds write in compute_gradients was not reported" >&2
  echo "  (the canary in scripts/oclgrind.sh may no longer match kernels/gradient.cl; see $logs/canary.log)" >&2
  exit 1
fi
# One run's verdict: its exit status, Oclgrind's log (any text is a report) and, where `expect` is
# given, a line of its output that shows it ran on the simulator.
judge() {  # label rc log output expect
  local label=$1 rc=$2 log=$3 output=$4 expect=$5
  if ((rc != 0)); then
    echo "oclgrind: FAIL (exit $rc): $label" >&2
    tail -n 5 "$output" >&2
    fail=1
  elif [[ -s "$log" ]] && grep -q '[^[:space:]]' "$log"; then
    echo "oclgrind: FAIL (Oclgrind reported): $label" >&2
    head -n 30 "$log" >&2
    fail=1
  elif [[ -n "$expect" ]] && ! grep -q "$expect" "$output"; then
    echo "oclgrind: FAIL: $label did not run on the Oclgrind simulator" >&2
    fail=1
  else
    printf 'oclgrind: ok %3ds  %s\n' $((SECONDS - t0)) "$label"
  fi
}
# Oclgrind 21.10 can abort while it tears down after a clean run of the test suite (exit 134,
# glibc's "corrupted double-linked list", after Catch's "All tests passed", with an empty log;
# the same cases on PoCL under ASan are clean): seen for the paged atlas case, and since the
# ray-march program holds the three stage files also for two small [stage] cases. That abort
# alone is not a failure: exit_abort_only RC OUTPUT gives 0 then, else RC.
exit_abort_only() {
  local rc=$1 output=$2
  if ((rc == 134)) && grep -q "^All tests passed" "$output" && grep -q "corrupted double-linked list" "$output"; then
    echo 0
  else
    echo "$rc"
  fi
}
# 2. The real kernels: each command must exit 0 and leave an empty log.
for cmd in "${commands[@]}"; do
  n=$((n + 1))
  log=$logs/$n.log
  t0=$SECONDS
  rc=0
  # shellcheck disable=SC2086  # the command is a list of words by design
  run_checks=("${checks[@]}")
  [[ "$cmd" == *"--density-fetch image"* ]] && run_checks=(--check-api --data-races --build-options -cl-opt-disable)
  [[ "$cmd" == render*"--storage bricks"* ]] && run_checks=(--check-api --data-races --build-options -cl-opt-disable)
  bin=$exe
  env=()
  if [[ "$cmd" == mpi:* ]]; then
    bin=$build/volrender-mpi
    cmd=${cmd#mpi:}
    # OpenMPI's hwloc probes OpenCL devices with vendor queries the simulator refuses
    # (CL_INVALID_VALUE from clGetDeviceInfo, not volrender's calls): without its OpenCL plugin.
    env=(HWLOC_COMPONENTS=-opencl)
  fi
  env "${env[@]}" oclgrind "${run_checks[@]}" --log "$log" "$bin" $cmd >"$logs/$n.out" 2>&1 || rc=$?
  expect=""
  [[ "$cmd" == info* ]] && expect='^device: Oclgrind'
  judge "$(basename "$bin") ${cmd//$out\//}" "$rc" "$log" "$logs/$n.out" "$expect"
done
# 3. The stage kernels of kernels/test_entry.cl (sampling and gradients, TF lookup, shadow
#    transmittance, the report's classifier, ray-box, the three ray-march stages, the
#    pre-integrated segment), through the test suite's [stage] cases, one process per case: with
#    all of them in one process Oclgrind 21.10 reports uninitialised values in gradient_norm_max
#    and then aborts at exit ("corrupted double-linked list"; each case alone, and the same
#    process on PoCL under ASan, is clean).
if [[ -x "$build/vr_tests" ]]; then
  while IFS= read -r case_name; do
    [[ -n "$case_name" ]] || continue
    n=$((n + 1))
    log=$logs/$n.log
    t0=$SECONDS
    rc=0
    # A comma in a Catch test spec separates names: escaped, it is part of the name.
    oclgrind "${checks[@]}" --log "$log" "$build/vr_tests" "${case_name//,/\\,}" >"$logs/$n.out" 2>&1 || rc=$?
    rc=$(exit_abort_only "$rc" "$logs/$n.out")
    judge "vr_tests \"$case_name\"" "$rc" "$log" "$logs/$n.out" 'run on: Oclgrind'
  done < <("$build/vr_tests" "[stage]" --list-test-names-only 2>/dev/null | grep -v '^$')
fi
# 4. A brick atlas split into pages (VR_BRICK_PAGED), which only the test suite makes on small
#    volumes: its case renders every gradient, interpolation and shadow path from pages. Checked
#    without uninitialised values, as the other brick runs. Oclgrind 21.10 may then abort at exit
#    ("corrupted double-linked list", after Catch's summary, the log empty; the same case on PoCL
#    under ASan is clean): that abort alone is not a failure.
# (Catch2 2 exits with the number of tests it lists: the names are taken whatever the status.)
paged_case=""
[[ -x "$build/vr_tests" ]] && paged_case=$("$build/vr_tests" "[bricks]" --list-test-names-only 2>/dev/null || true)
if grep -q "^an atlas split" <<<"$paged_case"; then
  n=$((n + 1))
  log=$logs/$n.log
  t0=$SECONDS
  rc=0
  oclgrind --check-api --data-races --build-options -cl-opt-disable --log "$log" "$build/vr_tests" "an atlas split*" \
    >"$logs/$n.out" 2>&1 || rc=$?
  rc=$(exit_abort_only "$rc" "$logs/$n.out")
  judge "vr_tests \"an atlas split*\" (paged brick atlas)" "$rc" "$log" "$logs/$n.out" 'run on: Oclgrind'
fi
echo "oclgrind: $n commands in $((SECONDS - start))s, logs in $logs"
exit $fail
