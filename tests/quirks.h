// Driver quirks: the one place that says which device test a driver cannot pass, and why.
//
// A test that one OpenCL implementation cannot pass for a reason outside volrender carries the
// tag below in its TEST_CASE (tags are string literals: "[device][cache]" VR_QUIRK_...).
// scripts/test.sh leaves a platform's [quirk-KEY] tests out of that platform's pass (KEY: the
// first word of the platform name, lowercased: rusticl) and lists every one in its summary, so
// nothing is skipped silently; every other failure fails the run. Each entry: driver and the
// version it was seen with, what happens, why it cannot be worked around in the test, and what
// still covers the path. Keep docs/portability.md's "Quirks met" table in step with this file.
#pragma once

// rusticl (Mesa 22.3.6, llvmpipe): clCreateProgramWithBinary on a binary it cannot parse panics
// in Rust ("unknown version", gallium/frontends/rusticl/core/program.rs) and aborts the whole
// process instead of returning CL_INVALID_BINARY, so the case that hands a driver a garbage
// binary cannot run there. volrender itself never meets it: a cache entry reaches the driver only
// when its key (source, options, platform, device and driver versions) and its payload's SHA-256
// match, i.e. a binary this very driver wrote. The truncated, flipped and foreign-key entries are
// still tested on rusticl ("a corrupt or foreign cache entry ...").
#define VR_QUIRK_RUSTICL_BINARY_PANIC "[quirk-rusticl]"
