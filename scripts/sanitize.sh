#!/usr/bin/env bash
# Builds volrender and its tests with AddressSanitizer + UndefinedBehaviorSanitizer (RelWithDebInfo,
# build-asan/ or $1) and runs the whole ctest suite with them: any memory error, undefined
# behaviour or leak in project code fails the test it happens in. Leaks inside PoCL and LLVM
# (process-lifetime driver state) are suppressed by library name in tests/lsan.supp.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-asan}
shift || true
# No Python module: an ASan-built extension cannot load into an uninstrumented interpreter.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVOLRENDER_SANITIZE=ON -DVOLRENDER_PYTHON=OFF "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"

export POCL_CACHE_DIR=$build/pocl-cache  # its own: kernels compile once per build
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
