#!/usr/bin/env bash
# `volrender-mpi render --distribute frames` under mpirun (ctest "mpi: render --distribute"):
# frames byte-identical to one volrender process for P = 2 and 3 (a turntable and a series);
# every failure (a bad file before any frame, a frame that cannot be written on one rank, a
# video (one file, several writers), a usage error) ends all ranks with exit 2, one line on
# stderr, no frame. --distribute bricks: test_bricks.sh.
#   test_render.sh MPIEXEC VOLRENDER_MPI VOLRENDER WORKDIR
set -uo pipefail
# shellcheck source=tests/mpi/common.sh
source "$(dirname "$0")/common.sh"

scene=(--width 48 --height 48 --backend opencl)
bucky=$root/data/derived/bucky_32x32x32.a5.bin

# frames_equal DIR_A DIR_B N NAME: N frames NAME_000i.png, the same bytes in both folders.
frames_equal() {
  local i f
  for ((i = 0; i < $3; i++)); do
    f=$(printf '%s_%04d.png' "$4" "$i")
    cmp -s "$1/$f" "$2/$f" || fail "$2/$f differs from one process's (or is missing)"
  done
  [[ $(ls "$2" | wc -l) == "$3" ]] || fail "$2 holds $(ls "$2" | wc -l) files, not $3"
}

# A turntable of 5 frames: one process, then 2 and 3 ranks.
mkdir -p "$work/one" "$work/p2" "$work/p3"
"$vr" render --volume "$bucky" "${scene[@]}" --frames 5 --out "$work/one/t.png" 2>/dev/null || fail "volrender turntable"
for np in 2 3; do
  mpi "$np" render --distribute frames --volume "$bucky" "${scene[@]}" --frames 5 --out "$work/p$np/t.png" ||
    fail "volrender-mpi -np $np turntable"
  frames_equal "$work/one" "$work/p$np" 5 t
done

# A series of 3 files under one value window.
for i in 0 1 2; do
  "$vr" convert "$bucky" "$work/s$i.bin" --range 0,$((i + 1)) >/dev/null || fail "convert s$i"
done
series=("$work/s0.bin" "$work/s1.bin" "$work/s2.bin")
mkdir -p "$work/seq1" "$work/seq2"
"$vr" render --sequence "${series[@]}" "${scene[@]}" --out "$work/seq1/s.png" 2>/dev/null || fail "volrender sequence"
mpi 2 render --sequence "${series[@]}" "${scene[@]}" --out "$work/seq2/s.png" || fail "volrender-mpi sequence"
frames_equal "$work/seq1" "$work/seq2" 3 s

# expect_failure NAME EXPECT_IN_MESSAGE DIR ARGS...: exit 2, exactly one stderr line from
# volrender naming the problem, nothing left in DIR but what the case put there.
expect_failure() {
  local name=$1 expect=$2 dir=$3 rc=0 before
  shift 3
  before=$(ls "$dir")
  mpi 3 "$@" 2>"$work/err" >/dev/null || rc=$?
  [[ $rc == 2 ]] || fail "$name: exit $rc, not 2"
  [[ $(wc -l <"$work/err") == 1 ]] || fail "$name: stderr is not one line: $(cat "$work/err")"
  grep -q "^volrender: .*$expect" "$work/err" || fail "$name: stderr does not name '$expect': $(cat "$work/err")"
  [[ $(ls "$dir") == "$before" ]] || fail "$name: output left behind: $(ls "$dir")"
}
mkdir -p "$work/bad"
expect_failure "bad last file" "missing.bin" "$work/bad" \
  render --sequence "${series[@]}" "$work/missing.bin" "${scene[@]}" --out "$work/bad/s.png"
# Frame 1 (rank 1's) cannot be written, after ranks 0 and 2 wrote theirs: they remove them.
mkdir -p "$work/late/t_0001.png"
expect_failure "unwritable frame on one rank" "t_0001.png" "$work/late" \
  render --volume "$bucky" "${scene[@]}" --frames 3 --out "$work/late/t.png"
expect_failure "video" "one video" "$work/bad" \
  render --volume "$bucky" "${scene[@]}" --frames 2 --out "$work/bad/v.mp4"
expect_failure "usage error" "usage error" "$work/bad" \
  render --no-such-flag --volume "$bucky" --out "$work/bad/u.png"

if ((failures)); then exit 1; fi
rm -rf "$work"
echo "test_render.sh: all checks passed"
