// Work-group shapes chosen from what the device and the compiled kernel report, in one place:
// every launch of volrender (ray-march tiles, gradient and max-norm reductions, macrocell and
// light-volume builds) takes its local size from here, never a fixed number (README
// "Portability"). Drivers differ widely: PoCL's CPU device takes 4096 work-items per group,
// rusticl on llvmpipe limited the max-norm kernels to 32, a GPU wants multiples of 32 or 64.
#pragma once
#include <array>
#include <cstddef>

#include "cl/runtime.h"

namespace vr::cl {

// The limits one kernel has on one device.
struct LaunchLimits {
  size_t kernel_work_group = 1;   // CL_KERNEL_WORK_GROUP_SIZE (already capped by the device's maximum)
  size_t preferred_multiple = 1;  // CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE
  std::array<size_t, 3> max_item{{1, 1, 1}};  // CL_DEVICE_MAX_WORK_ITEM_SIZES
  size_t local_mem_free = 0;      // CL_DEVICE_LOCAL_MEM_SIZE minus the kernel's own CL_KERNEL_LOCAL_MEM_SIZE
};

// Queries the limits of `kernel` on the context's device.
LaunchLimits query_launch_limits(const Context& ctx, const Kernel& kernel);

// The rule (pure, unit-tested in tests/test_launch_shape.cpp): each axis of the shape asked for
// is cut to the device's per-axis maximum; then, while the group holds more work-items than the
// kernel's limit (and, with `local_bytes_per_item` of __local memory a work-item, than the free
// local memory holds), the last axis with more than one work-item is cut to what the others
// leave room for (at least 1), z before y before x. Any size is allowed, power of two or not;
// every axis stays at least 1. Throws DeviceLimitError when not even one work-item's local
// memory fits.
std::array<size_t, 3> choose_local_size(const LaunchLimits& limits, std::array<size_t, 3> wanted,
                                        size_t local_bytes_per_item = 0);

// The default wish for a kernel of `dims` (1 to 3) dimensions, cut by choose_local_size: 64
// work-items, or the preferred multiple if larger; in 2-D and 3-D, x takes the preferred
// multiple (at least 8) and y the rest (8x8 on PoCL, 32x2 where the multiple is 32), so a
// SIMD lane group or warp is filled along a row.
std::array<size_t, 3> default_local_size(const LaunchLimits& limits, unsigned dims);

// Launches `kernel` over `global` (`dims` axes) with the default shape for its limits on the
// context's device; returns the shape used.
std::array<size_t, 3> launch_default(const Context& ctx, const Kernel& kernel, unsigned dims, const size_t* global,
                                     cl_event* event = nullptr);

}  // namespace vr::cl
