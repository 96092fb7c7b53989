// Kernels and events: argument binding, launches checked against the kernel's limits, timings.
#include "cl/runtime.h"

namespace vr::cl {

Kernel::Kernel(const Program& program, const char* name) : name_(name) {
  cl_int status = CL_SUCCESS;
  kernel_ = KernelHandle(clCreateKernel(program.get(), name, &status));
  if (status != CL_SUCCESS) throw_cl_error(status, (std::string("clCreateKernel(") + name + ")").c_str());
}

void Kernel::launch(const Context& ctx, cl_uint dims, const size_t* global, const size_t* local, cl_event* event,
                    const size_t* offset) const {
  size_t rounded[3] = {1, 1, 1};
  if (local) {
    size_t threads = 1;
    for (cl_uint i = 0; i < dims; ++i) threads *= local[i];
    size_t kernel_limit = 0;
    VR_CL_CHECK(clGetKernelWorkGroupInfo(kernel_.get(), ctx.device().device, CL_KERNEL_WORK_GROUP_SIZE,
                                         sizeof(kernel_limit), &kernel_limit, nullptr));
    const size_t limit = std::min(kernel_limit, ctx.device().max_work_group_size);
    if (threads > limit)
      throw DeviceLimitError("work-group of " + std::to_string(threads) + " work-items for kernel " + name_ +
                             " exceeds the device limit of " + std::to_string(limit));
    for (cl_uint i = 0; i < dims; ++i) rounded[i] = (global[i] + local[i] - 1) / local[i] * local[i];
  } else {
    for (cl_uint i = 0; i < dims; ++i) rounded[i] = global[i];
  }
  VR_CL_CHECK(clEnqueueNDRangeKernel(ctx.queue(), kernel_.get(), dims, offset, rounded, local, 0, nullptr, event));
}

double event_milliseconds(cl_event event) {
  const EventHandle owned(event);
  VR_CL_CHECK(clWaitForEvents(1, &event));
  cl_ulong start = 0, end = 0;
  VR_CL_CHECK(clGetEventProfilingInfo(event, CL_PROFILING_COMMAND_START, sizeof(start), &start, nullptr));
  VR_CL_CHECK(clGetEventProfilingInfo(event, CL_PROFILING_COMMAND_END, sizeof(end), &end, nullptr));
  return double(end - start) * 1e-6;
}


}  // namespace vr::cl
