#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan, build-fuzz/) and fuzzes one parser for SECONDS:
# first every file in tests/fuzz/regressions/TARGET/ is replayed, then libFuzzer runs from the
# seeds (tests/fuzz/seeds/TARGET/, small files of data/ and tests/malformed/). Fails on any crash,
# leak, timeout or allocation over the limits; the reproducer lands in build-fuzz/fuzz-artifacts/.
#   scripts/fuzz.sh TARGET SECONDS     TARGET: bin raw nrrd nhdr mhd mha vtk, or "list"; also vdb nvdb
#                                      (OpenVDB/NanoVDB: not in "list", see docs/reliability.md)
#   env: VOLRENDER_FUZZ_BUILD (default build-fuzz), FUZZ_JOBS (parallel fuzzing processes, default 1)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${VOLRENDER_FUZZ_BUILD:-$root/build-fuzz}
target=${1:?usage: scripts/fuzz.sh TARGET SECONDS (TARGET: list to see them)}
seconds=${2:-20}

targets=$(sed -n 's/^set(VR_FUZZ_TARGETS \(.*\))$/\1/p' "$root/tests/fuzz/CMakeLists.txt")
if [[ "$target" == list ]]; then echo "$targets"; exit 0; fi
# By name only, never in "list" (tests/fuzz/CMakeLists.txt says why).
library_targets=$(sed -n 's/^set(VR_FUZZ_LIBRARY_TARGETS \(.*\))$/\1/p' "$root/tests/fuzz/CMakeLists.txt")
if ! [[ " $targets $library_targets " == *" $target "* ]]; then
  echo "fuzz.sh: unknown target '$target' (have: $targets $library_targets)" >&2
  exit 2
fi
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a whole number" >&2; exit 2; }

# Configure once; rebuilding is incremental. -O1 -g1 as in sanitize.sh (line tables for the reports;
# 7 targets fuzz 140 s of the pass's 432 s in CI: the rest is mostly the build).
mkdir -p "$build"
if ! { [[ -f "$build/CMakeCache.txt" ]] ||
       cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
             "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DVOLRENDER_FUZZ=ON -DVOLRENDER_TESTS=OFF; } \
       >"$build/fuzz-build.log" 2>&1 ||
   ! cmake --build "$build" --target "fuzz_$target" -j"$(nproc)" >>"$build/fuzz-build.log" 2>&1; then
  tail -n 40 "$build/fuzz-build.log" >&2
  echo "fuzz $target: the fuzz build failed (log: $build/fuzz-build.log)" >&2
  exit 1
fi
exe=$build/tests/fuzz/fuzz_$target

# The extension whose files seed this target (the raw target needs its 4-byte options prefix).
ext=$target
seeds=$build/fuzz-seeds/$target
corpus=$build/fuzz-corpus/$target        # grows across runs: new interesting inputs land here
artifacts=$build/fuzz-artifacts/$target
rm -rf "$seeds"
mkdir -p "$seeds" "$corpus" "$artifacts"
cp "$root/tests/fuzz/seeds/$target/"* "$seeds/" 2>/dev/null || true
small() { [[ -f "$1" ]] && (($(stat -c %s "$1") <= 400000)); }  # keep iterations fast
marker=$'\n#-fuzz-data-#\n'
case $target in
  raw)
    # prefix: dtype uint8, nx, ny, nz = whatever the file holds (see fuzz_volume.h)
    small "$root/data/cuda-samples/Bucky.raw" && { printf '\000\040\040\000'; cat "$root/data/cuda-samples/Bucky.raw"; } >"$seeds/bucky.raw"
    small "$root/data/vtk-data/HeadMRVolume.raw" && { printf '\000\060\076\000'; cat "$root/data/vtk-data/HeadMRVolume.raw"; } >"$seeds/headmr.raw"
    ;;
  mhd)
    mhd=$root/data/vtk-data/HeadMRVolume.mhd
    [[ -f "$mhd" ]] && { sed 's/^ElementDataFile.*/ElementDataFile = data.raw/' "$mhd"; printf '%s' "$marker";
                         cat "${mhd%.mhd}.raw"; } >"$seeds/headmr.mhd"
    ;;
  mha)
    mhd=$root/data/vtk-data/HeadMRVolume.mhd
    [[ -f "$mhd" ]] && { sed 's/^ElementDataFile.*/ElementDataFile = LOCAL/' "$mhd"; cat "${mhd%.mhd}.raw"; } >"$seeds/headmr.mha"
    ;;
  nrrd)
    small "$root/data/cuda-samples/Bucky.raw" &&
      { printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 32 32 32\nencoding: raw\n\n'; cat "$root/data/cuda-samples/Bucky.raw"; } >"$seeds/bucky.nrrd"
    ;;
  nhdr)
    small "$root/data/cuda-samples/Bucky.raw" &&
      { printf 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 32 32 32\nencoding: raw\ndata file: data.raw\n%s' "$marker";
        cat "$root/data/cuda-samples/Bucky.raw"; } >"$seeds/bucky.nhdr"
    ;;
esac
shopt -s nullglob
for f in "$root"/data/*/*."$ext" "$root"/tests/malformed/*."$ext"; do
  if small "$f"; then cp "$f" "$seeds/$(basename "$(dirname "$f")")_$(basename "$f")"; fi
done
shopt -u nullglob

# Sanitizer settings: every report is fatal; leaks are checked at exit (-detect_leaks=1).
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# The harness's scratch files go here, so even a crashed run leaves nothing in /tmp.
scratch=$(mktemp -d "$build/fuzz-tmp.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
export TMPDIR=$scratch
limits=(-rss_limit_mb=2048 -malloc_limit_mb=64 -timeout=10 -detect_leaks=1)
case $target in
  vdb|nvdb)
    # OpenVDB 10.0.1 allocates the size a compressed chunk declares before reading it
    # (io::bloscFromStream, found by this target): a corrupt size asks for terabytes. The Release
    # build gets std::bad_alloc or a read error, both exit 2; here the allocator returns null so
    # that it does the same, and single allocations are not limited (RSS still is).
    # alloc_dealloc_mismatch=0: tests/fuzz/vdb_alloc.h replaces operator new/delete with malloc/free.
    export ASAN_OPTIONS=$ASAN_OPTIONS:allocator_may_return_null=1:alloc_dealloc_mismatch=0
    # OpenVDB's own leak on that error path (tests/lsan.supp names it).
    export LSAN_OPTIONS=suppressions=$root/tests/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}
    limits=(-rss_limit_mb=2048 -malloc_limit_mb=16777216 -timeout=10 -detect_leaks=1)
    ;;
esac

regressions=("$root/tests/fuzz/regressions/$target"/*)
if [[ -e "${regressions[0]}" ]]; then
  echo "fuzz $target: replaying ${#regressions[@]} regression input(s)"
  "$exe" "${limits[@]}" "${regressions[@]}" </dev/null >"$build/fuzz-$target-replay.log" 2>&1 ||
    { cat "$build/fuzz-$target-replay.log"; echo "fuzz $target: a regression input fails again" >&2; exit 1; }
fi

echo "fuzz $target: ${seconds}s from $(ls "$seeds" | wc -l) seeds + $(ls "$corpus" | wc -l) corpus inputs"
log=$build/fuzz-$target.log
jobs=${FUZZ_JOBS:-1}
parallel=()
((jobs > 1)) && parallel=(-fork="$jobs" -ignore_crashes=0)
if ! "$exe" "${limits[@]}" "${parallel[@]}" -max_total_time="$seconds" -print_final_stats=1 \
      -artifact_prefix="$artifacts/" "$corpus" "$seeds" </dev/null >"$log" 2>&1; then
  tail -n 60 "$log"
  echo "fuzz $target: FAILED; reproducer(s) in $artifacts/ (full log: $log)." >&2
  echo "  Replay: $exe FILE; keep it as a regression: cp FILE tests/fuzz/regressions/$target/NAME" >&2
  exit 1
fi
grep -E '^(stat::number_of_executed_units|stat::peak_rss_mb|stat::new_units_added)' "$log" | tr '\n' ' '
echo
