#!/usr/bin/env bash
# `volrender-mpi render --distribute bricks` under mpirun (ctests "mpi: render --distribute bricks:
# GROUP", one per group below, so that each runs well inside its timeout on a busy machine):
# the composited image equals one volrender process's within 1e-5 per channel with early termination
# off (1/255 with it on) for P = 1..5; every blend mode at P = 3 (also on rays whose samples all lie
# on voxel planes, brick faces included); an odd-sized volume read from gzip NRRD (decoded as a
# stream) and as a .vdb (each rank's grid clipped to its brick), and an anisotropic headerless raw
# volume (read by seeking) with an orthographic, clipped, jittered view; each rank's device bytes
# about 1/P of the volume plus ghosts (bench); a turntable; a failing rank (a NaN in one brick
# only), shadows, video, --procedural and --channel end all ranks with exit 2, one line on stderr,
# no output;
# so does a rank that fails on its own after the inputs were agreed (no device, kernels that do not
# build).
#   test_bricks.sh MPIEXEC VOLRENDER_MPI VOLRENDER WORKDIR [GROUP...]
# GROUP: composite (P = 1..5), compositing (early termination, backward with a TF), mip-minip,
# average-isosurface, files (gzip NRRD, .vdb, raw), planes (samples on voxel planes, a
# turntable), bench (device bytes), failures (exit 2 before any output), late-failures (one rank
# failing on its own); none: all of them, in this order.
set -uo pipefail
# shellcheck source=tests/mpi/common.sh
source "$(dirname "$0")/common.sh"

iron=$root/data/derived/ironProt_68x68x68.a5.bin       # 68^3, densities as stored
carotid=$root/data/derived/carotid_76x49x45.a5.bin     # odd sizes
scene=(--width 96 --height 96 --backend opencl)

# same NAME TOL ONE.pfm MANY.pfm: max |difference| per channel within TOL.
same() {
  local err
  err=$("$vr" diff "$3" "$4" 2>&1 | awk '/^max_abs_error:/ {print $2}')
  [[ -n $err ]] || { fail "$1: no image to compare ($3, $4)"; return; }
  awk -v e="$err" -v t="$2" 'BEGIN { exit !(e <= t) }' || fail "$1: max_abs_error $err > $2"
  echo "test_bricks.sh: $1: max_abs_error $err (tolerance $2)"
}
# case NAME NP TOL VOLUME_ARGS... -- RENDER_ARGS...: one process vs NP ranks.
case_() {
  local name=$1 np=$2 tol=$3
  shift 3
  local args=("$@")
  "$vr" render "${args[@]}" "${scene[@]}" --out "$work/$name.one.pfm" 2>/dev/null || { fail "$name: volrender"; return; }
  mpi "$np" render --distribute bricks "${args[@]}" "${scene[@]}" --out "$work/$name.pfm" || { fail "$name: volrender-mpi -np $np"; return; }
  same "$name" "$tol" "$work/$name.one.pfm" "$work/$name.pfm"
}

off=(--early-termination 1)
# The .bin's payload as headerless raw, made once per work folder for the groups that read it.
iron_raw() { [[ -f $work/iron.raw ]] || tail -c +25 "$iron" >"$work/iron.raw"; }

group_composite() {
  for np in 1 2 3 4 5; do
    case_ "composite-P$np" "$np" 1e-5 --volume "$iron" "${off[@]}"
  done
}

group_compositing() {
  case_ "early-termination-P3" 3 0.0039216 --volume "$iron" --early-termination 0.95
  case_ "backward-tf-P3" 3 1e-5 --volume "$iron" --composite backward --colormap inferno \
    --opacity-points 0:0,0.2:0,0.5:0.05,1:0.6 --gradients on-the-fly
}

# blend_case BLEND: one blend mode at P = 3 (each compiles its own kernels on every rank).
blend_case() {
  case_ "$1-P3" 3 1e-5 --volume "$iron" --blend "$1" --iso 0.3 --colormap viridis --opacity-points 0:0,1:1
}
group_mip_minip() { blend_case mip && blend_case minip; }
group_average_isosurface() { blend_case average && blend_case isosurface; }

group_files() {
  # Odd-sized, from gzip NRRD (values mapped by the file's min..max: the ranks reduce it).
  "$vr" convert "$carotid" "$work/carotid.nrrd" --encoding gzip >/dev/null || fail "convert carotid"
  case_ "odd-gzip-P4" 4 1e-5 --volume "$work/carotid.nrrd" "${off[@]}" --azimuth 40 --elevation 25
  # OpenVDB: each rank reads the grid clipped to its brick (its active box from the grid's metadata).
  "$vr" convert "$carotid" "$work/carotid.vdb" >/dev/null || fail "convert carotid to vdb"
  case_ "vdb-P3" 3 1e-5 --volume "$work/carotid.vdb" "${off[@]}" --azimuth 40 --elevation 25
  # Anisotropic headerless raw (the .bin's payload), orthographic and clipped.
  iron_raw
  raw=(--volume "$work/iron.raw" --dims 68,68,68 --dtype float32 --spacing 1,1.5,2.5)
  case_ "anisotropic-raw-P3" 3 1e-5 "${raw[@]}" "${off[@]}" --projection orthographic --azimuth 30 --clip y:0.05:0.3 \
    --jitter --frame 3
}

group_planes() {
  # A turntable: every frame composited (one checkpoint per frame on every rank).
  mkdir -p "$work/turn1" "$work/turn2"
  "$vr" render --volume "$iron" "${scene[@]}" "${off[@]}" --frames 2 --out "$work/turn1/t.pfm" 2>/dev/null || fail "volrender turntable"
  mpi 2 render --distribute bricks --volume "$iron" "${scene[@]}" "${off[@]}" --frames 2 --out "$work/turn2/t.pfm" ||
    fail "volrender-mpi -np 2 turntable"
  for f in t_0000.pfm t_0001.pfm; do same "turntable-P2 $f" 1e-5 "$work/turn1/$f" "$work/turn2/$f"; done
  [[ $(ls "$work/turn2" | wc -l) == 2 ]] || fail "turntable: $(ls "$work/turn2" | wc -l) files, not 2"

  # Rays along x through a 65^3 grid (spacing 1/64) from x = -2 with dt = 1/64: every sample lies
  # exactly on a voxel plane, the bricks' faces included, so a closed owned interval (a sample
  # taken twice) or ghost width 1 (a gradient at the isosurface refinement across a face) shows.
  iron_raw
  head -c $((4 * 65 * 65 * 65)) "$work/iron.raw" >"$work/cube65.raw"
  planes=(--volume "$work/cube65.raw" --dims 65,65,65 --dtype float32 --projection orthographic
    --camera-pos -2,0.5,0.5 --look-at 0,0.5,0.5 --dt 0.015625 "${off[@]}")
  for blend in composite average isosurface; do
    case_ "planes-$blend-P3" 3 1e-5 "${planes[@]}" --blend "$blend" --iso 0.3
  done
}

group_bench() {
  # Device bytes: each rank about 1/P of one process's, plus its ghost layers.
  bytes() { awk '/^ *[0-9]+ +[0-9]+ +[0-9]+ +[0-9]+ / {print $4}'; }
  whole=$(mpi 1 bench --distribute bricks --volume "$iron" "${scene[@]}" --repeat 1 | bytes)
  per=$(mpi 4 bench --distribute bricks --volume "$iron" "${scene[@]}" --repeat 1 | tee "$work/bench4.txt" | bytes)
  [[ -n $whole && $(wc -w <<<"$per") == 4 ]] || fail "bench: no device bytes ($whole / $per)"
  for b in $per; do
    # 68^3 in 4 bricks of 34x34x68 voxel steps: 36..37 voxels a side with ghosts: 1.15-1.2 x 1/4.
    awk -v b="$b" -v w="$whole" 'BEGIN { r = b / (w / 4); exit !(r > 1.05 && r < 1.3) }' ||
      fail "bench: a rank's device bytes $b are not ~1/4 of $whole plus ghosts"
  done
  echo "test_bricks.sh: device bytes: whole $whole, per rank of 4: $per"
}

# expect_failure NAME EXPECT_IN_MESSAGE ARGS...: exit 2, one line naming the problem, no output.
expect_failure() {
  local name=$1 expect=$2 rc=0
  shift 2
  mkdir -p "$work/bad"
  mpi 3 "$@" 2>"$work/err" >/dev/null || rc=$?
  [[ $rc == 2 ]] || fail "$name: exit $rc, not 2"
  [[ $(wc -l <"$work/err") == 1 ]] || fail "$name: stderr is not one line: $(cat "$work/err")"
  grep -q "^volrender: .*$expect" "$work/err" || fail "$name: stderr does not name '$expect': $(cat "$work/err")"
  [[ -z $(ls "$work/bad") ]] || fail "$name: output left behind: $(ls "$work/bad")"
}
group_failures() {
  # A NaN in the last voxel: only the ranks whose region holds it fail (the others read no NaN).
  iron_raw
  cp "$work/iron.raw" "$work/nan.raw" && printf '\x00\x00\xc0\x7f' | dd of="$work/nan.raw" bs=1 seek=$((4 * (68 * 68 * 68 - 1))) conv=notrunc status=none
  expect_failure "NaN in one brick" "NaN" render --distribute bricks --volume "$work/nan.raw" --dims 68,68,68 --dtype float32 "${scene[@]}" --out "$work/bad/n.png"
  expect_failure "shadows" "shadows" render --distribute bricks --volume "$iron" --shadows rays "${scene[@]}" --out "$work/bad/s.png"
  expect_failure "video" "video" render --distribute bricks --volume "$iron" "${scene[@]}" --frames 2 --out "$work/bad/v.mp4"
  expect_failure "procedural" "--volume file" render --distribute bricks --procedural sphere "${scene[@]}" --out "$work/bad/p.png"
  # Bricks read the density by region only (docs/media.md): channels are refused.
  expect_failure "channels" "channels are not carried by --distribute bricks" render --distribute bricks --volume "$iron" --channel "t=$iron" "${scene[@]}" --out "$work/bad/c.png"
}

# expect_late_failure NAME CODE EXPECT_IN_MESSAGE ENV ARGS...: rank 3 of 3 runs with ENV.
expect_late_failure() {
  local name=$1 code=$2 expect=$3 env=$4 rc=0
  shift 4
  mkdir -p "$work/bad"
  timeout 100 "$mpiexec" -q --oversubscribe -np 2 "$vmpi" "$@" : -np 1 -x "$env" -x VOLRENDER_CACHE_DIR=off "$vmpi" "$@" \
    2>"$work/err" >/dev/null || rc=$?
  [[ $rc == "$code" ]] || fail "$name: exit $rc, not $code"
  # One message (a build log may follow it; PoCL's compiler may print "N errors generated").
  grep -q "^volrender: .*$expect" "$work/err" || fail "$name: stderr does not name '$expect': $(head -n 3 "$work/err")"
  [[ $(grep -c '^volrender:' "$work/err") == 1 ]] || fail "$name: not one message: $(cat "$work/err")"
  [[ -z $(ls "$work/bad") ]] || fail "$name: output left behind: $(ls "$work/bad")"
}
# One rank of 3 fails after the inputs were agreed (MPMD: its own environment): no device for
# it (before the upload's checkpoint), or kernels that do not build (at the first frame's render,
# also in bench): every rank ends with that rank's exit code, nothing written, no hang.
group_late_failures() {
  printf 'this is not OpenCL;\n' >"$work/broken.cl"
  mkdir -p "$work/kernels" && cp "$root"/kernels/* "$work/kernels/" && cat "$work/broken.cl" >>"$work/kernels/raymarch.cl"
  expect_late_failure "no device on one rank" 3 "no OpenCL device" VOLRENDER_DEVICE=no-such-device \
    render --distribute bricks --volume "$iron" "${scene[@]}" --out "$work/bad/d.png"
  expect_late_failure "kernel build fails on one rank" 4 "kernel build failed" VOLRENDER_KERNEL_DIR="$work/kernels" \
    render --distribute bricks --volume "$iron" "${scene[@]}" --frames 2 --out "$work/bad/k.png"
  expect_late_failure "bench: kernel build fails on one rank" 4 "kernel build failed" VOLRENDER_KERNEL_DIR="$work/kernels" \
    bench --distribute bricks --volume "$iron" "${scene[@]}" --repeat 1
}

groups=("${@:5}")
all=(composite compositing mip-minip average-isosurface files planes bench failures late-failures)
((${#groups[@]})) || groups=("${all[@]}")
for g in "${groups[@]}"; do
  if [[ " ${all[*]} " == *" $g "* ]]; then "group_${g//-/_}"; else fail "unknown group '$g'"; fi
done

if ((failures)); then exit 1; fi
rm -rf "$work"
echo "test_bricks.sh: all checks passed (${groups[*]})"
