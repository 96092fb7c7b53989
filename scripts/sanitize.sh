#!/usr/bin/env bash
# Builds volrender and its tests with AddressSanitizer + UndefinedBehaviorSanitizer (-O1 -g1,
# build-asan/ or $1) and runs the whole ctest suite with them: any memory error, undefined
# behaviour or leak in project code fails the test it happens in. Leaks inside PoCL and LLVM
# (process-lifetime driver state) are suppressed by library name in tests/lsan.supp. The pass
# runs on PoCL alone: the ICD loader is pointed at a folder holding only PoCL's vendor file, so
# other installed drivers (Mesa's rusticl and Clover leak at exit) are never loaded.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-asan}
shift || true
# No Python module: an ASan-built extension cannot load into an uninstrumented interpreter.
# -O1 -g1 (line tables: sanitizer reports keep file:line), not RelWithDebInfo's -O2 -g: the build
# was 19 of the pass's 24 minutes on 2 cores, and a heavy TU compiles 1.7-1.9x faster this way
# (openvdb_read.cpp 18.3 -> 10.7 s, test_media.cpp 14.8 -> 7.8 s), as ASan's own docs suggest -O1.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
  -DVOLRENDER_SANITIZE=ON -DVOLRENDER_PYTHON=OFF "$@" >/dev/null
# Only what the ctest suite runs: vr_tests and the volrender its CLI tests start. Not the rest of
# `all`: volrender-mpi and its library (the MPI tests are Release-only, see CMakeLists.txt).
cmake --build "$build" -j"$(nproc)" --target vr_tests volrender

export POCL_CACHE_DIR=$build/pocl-cache  # its own: kernels compile once per build
# OCL_ICD_VENDORS (ocl-icd) replaces /etc/OpenCL/vendors: only PoCL's .icd, copied from there.
pocl_icd=$(grep -l 'libpocl' /etc/OpenCL/vendors/*.icd 2>/dev/null | head -1 || true)
[[ -n "$pocl_icd" ]] || { echo "sanitize.sh: no PoCL vendor file in /etc/OpenCL/vendors (scripts/setup.sh installs pocl-opencl-icd)" >&2; exit 1; }
rm -rf "$build/icd-pocl-only"
mkdir -p "$build/icd-pocl-only"
cp "$pocl_icd" "$build/icd-pocl-only/"
export OCL_ICD_VENDORS=$build/icd-pocl-only
unset VOLRENDER_PLATFORM VOLRENDER_DEVICE RUSTICL_ENABLE
# Inherited by the volrender processes the CLI tests start.
# intercept_tls_get_addr=0: the sanitizer runtime of GCC <= 13 (LLVM <= 16; Debian 12 has GCC 12)
# takes a dynamic TLS block that starts 16 bytes into a page for a pre-2.25 glibc header and hands
# LeakSanitizer a bogus range; the leak scan at exit then dies with "Tracer caught signal 11" in a
# process that has no leak. PoCL and LLVM use dynamic TLS, so it hit the device tests now and then.
# Dynamic TLS blocks are ordinary heap chunks reachable from the thread's DTV: leaks are still found.
export ASAN_OPTIONS=intercept_tls_get_addr=0:detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1:${ASAN_OPTIONS:-}
export LSAN_OPTIONS=suppressions=$root/tests/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}
ctest --test-dir "$build" -j"$(nproc)" --output-on-failure
