// Work-group shapes from the device's and the kernel's limits (see launch_shape.h).
#include "cl/launch_shape.h"

#include <algorithm>
#include <string>

namespace vr::cl {

LaunchLimits query_launch_limits(const Context& ctx, const Kernel& kernel) {
  const cl_device_id dev = ctx.device().device;
  LaunchLimits l;
  size_t wg = 0, multiple = 0;
  cl_ulong kernel_local = 0;
  VR_CL_CHECK(clGetKernelWorkGroupInfo(kernel.get(), dev, CL_KERNEL_WORK_GROUP_SIZE, sizeof(wg), &wg, nullptr));
  VR_CL_CHECK(clGetKernelWorkGroupInfo(kernel.get(), dev, CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE,
                                       sizeof(multiple), &multiple, nullptr));
  VR_CL_CHECK(clGetKernelWorkGroupInfo(kernel.get(), dev, CL_KERNEL_LOCAL_MEM_SIZE, sizeof(kernel_local),
                                       &kernel_local, nullptr));
  l.kernel_work_group = std::max<size_t>(1, std::min(wg, ctx.device().max_work_group_size));
  l.preferred_multiple = std::max<size_t>(1, multiple);
  for (size_t a = 0; a < 3; ++a) l.max_item[a] = ctx.device().max_work_item[a];
  const cl_ulong device_local = ctx.device().local_mem;
  l.local_mem_free = device_local > kernel_local ? size_t(device_local - kernel_local) : 0;
  return l;
}

std::array<size_t, 3> choose_local_size(const LaunchLimits& limits, std::array<size_t, 3> wanted,
                                        size_t local_bytes_per_item) {
  size_t limit = std::max<size_t>(1, limits.kernel_work_group);
  if (local_bytes_per_item > 0) {
    const size_t fit = limits.local_mem_free / local_bytes_per_item;
    if (fit == 0)
      throw DeviceLimitError("the device's " + std::to_string(limits.local_mem_free) +
                             " bytes of free local memory hold no work-item of a kernel that needs " +
                             std::to_string(local_bytes_per_item));
    limit = std::min(limit, fit);
  }
  std::array<size_t, 3> s{};
  for (size_t a = 0; a < 3; ++a) s[a] = std::clamp<size_t>(wanted[a], 1, std::max<size_t>(1, limits.max_item[a]));
  for (size_t a = 3; a-- > 0;) {
    const size_t others = s[0] * s[1] * s[2] / s[a];
    if (others * s[a] <= limit) break;
    s[a] = std::max<size_t>(1, limit / others);  // others > limit: 1, and the next axis is cut
  }
  return s;
}

std::array<size_t, 3> default_local_size(const LaunchLimits& limits, unsigned dims) {
  const size_t multiple = std::max<size_t>(1, limits.preferred_multiple);
  const size_t total = std::max<size_t>(64, multiple);
  if (dims <= 1) return choose_local_size(limits, {total, 1, 1});
  const size_t x = std::max<size_t>(8, multiple);
  return choose_local_size(limits, {x, std::max<size_t>(1, total / x), 1});
}

std::array<size_t, 3> launch_default(const Context& ctx, const Kernel& kernel, unsigned dims, const size_t* global,
                                     cl_event* event) {
  const std::array<size_t, 3> local = default_local_size(query_launch_limits(ctx, kernel), dims);
  kernel.launch(ctx, cl_uint(dims), global, local.data(), event);
  return local;
}

}  // namespace vr::cl
