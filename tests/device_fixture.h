// One OpenCL context for every device test in the process, chosen like the executable chooses
// (VOLRENDER_PLATFORM / VOLRENDER_DEVICE, else first GPU, else first CPU). Without a device the
// device tests FAIL with a message: opt out explicitly with `ctest -LE device`.
#pragma once
#include "cl/runtime.h"

namespace vr::test {

const cl::Context& device_context();

}  // namespace vr::test
