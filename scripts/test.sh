#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test pass: the whole test suite on PoCL (device
# tests fail, never skip, without a device), the device tests again on every other OpenCL
# platform that has a device (rusticl on llvmpipe: RUSTICL_ENABLE=llvmpipe; Release build only),
# the Python module's pytest suite against the same build, the suite under ASan+UBSan, every
# kernel under Oclgrind, a short fuzz of every parser, and the browser viewer in headless Chromium.
#   VOLRENDER_PASSES="release platforms python viewer asan oclgrind fuzz" (default: all)  VOLRENDER_FUZZ_SECONDS=20 (per target)
# Every pass runs even after one fails; the script fails if any did. See docs/reliability.md.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
passes=" ${VOLRENDER_PASSES:-release platforms python viewer asan oclgrind fuzz} "
"$root/scripts/setup.sh" --test
"$root/scripts/build.sh"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/build/pocl-cache}
# Mesa's rusticl shows its llvmpipe (CPU) device only when asked for; PoCL stays the default
# device where both are CPUs (docs/portability.md), and each pass pins its platform.
export RUSTICL_ENABLE=${RUSTICL_ENABLE:-llvmpipe}
pocl="Portable Computing Language"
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

# The Release suite, then three planted kernel faults (scripts/mutants.sh --canaries), the way
# oclgrind.sh plants its canary: if the tests no longer catch them, a green suite proves nothing.
# Both on PoCL, pinned (a shell function: `env` cannot run it).
release_pass() {
  VOLRENDER_PLATFORM="$pocl" ctest --test-dir "$root/build" -j"$(nproc)" --output-on-failure || return 1
  VOLRENDER_PLATFORM="$pocl" "$root/scripts/mutants.sh" --canaries "$root/build"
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
# The browser viewer (docs/viewer.md): pytest on Debian's python3 and Selenium driving Debian's
# headless Chromium against a server in the viewer's venv; the state's unit tests import
# build/python's module. The venv and its module are set up before the pass (scripts/view.sh:
# a fresh machine's first pip build of the module takes minutes; later ones are incremental).
viewer_tests() {
  PYTHONPATH="$root/build/python" VOLRENDER_EXE="$root/build/volrender" \
    VOLRENDER_VIEW_PYTHON="$root/build/viewer-venv/bin/python" VOLRENDER_CACHE_DIR="$root/build/volrender-cache" \
    PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 -m pytest -q -p no:cacheprovider --durations=5 "$root/python/viewer_tests"
}

# Device tests on another platform: the Release suite's [device] cases through vr_tests, with
# the tests that platform cannot pass for a documented reason (tests/quirks.h, tag
# [quirk-KEY]) and the PoCL-only ones ([pocl]) left out and listed in the summary.
device_pass() {  # KEY PLATFORM_NAME
  local key=$1 name=$2
  local spec="[device]~[quirk-$key]~[pocl]"
  VOLRENDER_PLATFORM=$name VOLRENDER_CACHE_DIR=$root/build/volrender-cache \
    "$root/build/vr_tests" "$spec" --reporter compact --durations no
}
excluded_on() {  # KEY: the test names a platform's pass leaves out, for the summary
  local key=$1 name
  while IFS= read -r name; do
    [[ -n "$name" ]] && summary+=("        excluded on $key (quirk, tests/quirks.h): $name")
  done < <("$root/build/vr_tests" "[device][quirk-$key]" --list-test-names-only 2>/dev/null || true)
  while IFS= read -r name; do
    [[ -n "$name" ]] && summary+=("        not run on $key (tests PoCL itself, [pocl]): $name")
  done < <("$root/build/vr_tests" "[device][pocl]" --list-test-names-only 2>/dev/null || true)
}

run_pass release "test suite (Release) on $pocl and 3 mutant canaries" release_pass
# Every other platform that has a device, by the name `volrender devices` prints
# ("platform N: NAME (VENDOR)"); the key of its quirk tag is the name's first word, lowercased.
while IFS= read -r platform; do
  [[ "$platform" == "$pocl" || -z "$platform" ]] && continue
  key=$(echo "${platform%% *}" | tr '[:upper:]' '[:lower:]')
  run_pass platforms "device tests (Release) on $platform" device_pass "$key" "$platform"
  [[ "$passes" == *" platforms "* ]] && excluded_on "$key"
done < <("$root/build/volrender" devices 2>/dev/null | sed -n 's/^platform [0-9]*: \(.*\) (.*)$/\1/p')
run_pass python "Python module (pytest, build/python)" python_tests
if [[ "$passes" == *" viewer "* ]]; then
  echo
  echo "== viewer set-up (scripts/view.sh: venv and module in build/viewer-venv)"
  VOLRENDER_VIEW_SETUP_ONLY=1 "$root/scripts/view.sh" || echo "(viewer set-up failed: the viewer pass will fail)"
fi
run_pass viewer "browser viewer (pytest, headless Chromium, build/viewer-venv)" viewer_tests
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
