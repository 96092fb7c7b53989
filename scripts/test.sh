#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test pass: the whole test suite on the default
# OpenCL device (PoCL on a machine without a GPU; device tests fail, never skip, without one), the
# Python module's pytest suite against the same build, the suite under ASan+UBSan, every kernel
# under Oclgrind, and a short fuzz of every parser.
#   VOLRENDER_PASSES="release python asan oclgrind fuzz" (default: all)  VOLRENDER_FUZZ_SECONDS=20 (per target)
# Every pass runs even after one fails; the script fails if any did. See docs/reliability.md.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
passes=" ${VOLRENDER_PASSES:-release python asan oclgrind fuzz} "
"$root/scripts/setup.sh" --test
"$root/scripts/build.sh"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
echo "== OpenCL devices"
"$root/build/volrender" devices || echo "(none: the device tests will fail)"

failed=()
summary=()
# run_pass NAME HEADER COMMAND...: a header, the command, its time; a failure is recorded, not fatal.
run_pass() {
  local name=$1 header=$2 start=$SECONDS rc=0
  shift 2
  [[ "$passes" == *" $name "* ]] || return 0
  echo
  echo "== $header"
  "$@" || rc=$?
  local took=$((SECONDS - start))
  if ((rc == 0)); then
    summary+=("$(printf 'passed  %4ds  %s' "$took" "$header")")
  else
    summary+=("$(printf 'FAILED  %4ds  %s (exit %d)' "$took" "$header" "$rc")")
    failed+=("$name")
  fi
}
fuzz_all() {
  local t rc=0
  for t in $("$root/scripts/fuzz.sh" list); do
    "$root/scripts/fuzz.sh" "$t" "${VOLRENDER_FUZZ_SECONDS:-20}" || rc=1
  done
  return $rc
}

# The module built in build/python (Debian's /usr/bin/python3, see scripts/build.sh), the CLI of
# the same build to compare bytes and messages with; no second build.
python_tests() {
  local python=python3
  [[ -x /usr/bin/python3 ]] && python=/usr/bin/python3
  PYTHONPATH="$root/build/python" VOLRENDER_EXE="$root/build/volrender" \
    VOLRENDER_CACHE_DIR="$root/build/volrender-cache" PYTHONDONTWRITEBYTECODE=1 \
    "$python" -m pytest -q -p no:cacheprovider "$root/python/tests"
}

run_pass release "test suite (Release)" ctest --test-dir "$root/build" -j"$(nproc)" --output-on-failure
run_pass python "Python module (pytest, build/python)" python_tests
run_pass asan "test suite (ASan+UBSan, build-asan)" "$root/scripts/sanitize.sh" "$root/build-asan"
run_pass oclgrind "kernels under Oclgrind (memory, uninitialised values, data races, API)" "$root/scripts/oclgrind.sh" "$root/build"
run_pass fuzz "fuzzing every parser for ${VOLRENDER_FUZZ_SECONDS:-20}s (libFuzzer+ASan+UBSan, build-fuzz)" fuzz_all

echo
echo "== summary"
printf '%s\n' "${summary[@]}"
if ((${#failed[@]})); then
  echo "test.sh: FAILED: ${failed[*]}" >&2
  exit 1
fi
