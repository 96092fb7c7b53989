// Device memory: buffers and 3-D images, checked against the device's limits before allocating.
#include "cl/runtime.h"

#include <algorithm>
#include <sstream>
#include <string>

namespace vr::cl {

std::string format_mib(cl_ulong bytes) {
  std::ostringstream ss;
  ss.precision(1);
  ss << std::fixed << double(bytes) / (1024.0 * 1024.0) << " MiB";
  return ss.str();
}

namespace {

// Refuses an allocation the device cannot make, before asking the driver (DeviceLimitError).
void check_allocation(const DeviceInfo& dev, size_t bytes, const char* what) {
  if (bytes > dev.max_alloc)
    throw DeviceLimitError(std::string(what) + " needs " + format_mib(bytes) + " but the device's largest allocation is " +
                           format_mib(dev.max_alloc) + " (" + dev.name + ")");
  if (bytes > dev.global_mem)
    throw DeviceLimitError(std::string(what) + " needs " + format_mib(bytes) + " but the device has " + format_mib(dev.global_mem) +
                           " of global memory (" + dev.name + ")");
}

}  // namespace

Buffer::Buffer(const Context& ctx, size_t bytes, cl_mem_flags flags, const char* what) : bytes_(bytes) {
  const auto& dev = ctx.device();
  check_allocation(dev, bytes, what);
  cl_int status = CL_SUCCESS;
  // A zero-sized buffer is invalid in OpenCL; keep one word so empty inputs still bind.
  mem_ = MemHandle(clCreateBuffer(ctx.context(), flags, std::max<size_t>(bytes, 16), nullptr, &status));
  VR_CL_CHECK_STATUS(status, "clCreateBuffer");
}

Image3D::Image3D(const Context& ctx, size_t width, size_t height, size_t depth, const float* data, const char* what,
                 cl_event* event) {
  const auto& dev = ctx.device();
  if (!dev.image_support) throw DeviceLimitError(std::string(what) + ": the device has no image support (" + dev.name + ")");
  const size_t dims[3] = {width, height, depth};
  for (int a = 0; a < 3; ++a)
    if (dims[a] > dev.image3d_max[a])
      throw DeviceLimitError(std::string(what) + " of " + std::to_string(width) + "x" + std::to_string(height) + "x" +
                             std::to_string(depth) + " exceeds the device's 3-D image limit of " +
                             std::to_string(dev.image3d_max[0]) + "x" + std::to_string(dev.image3d_max[1]) + "x" +
                             std::to_string(dev.image3d_max[2]) + " (" + dev.name + ")");
  const size_t bytes = width * height * depth * sizeof(float);
  check_allocation(dev, bytes, what);
  // CL_R/CL_FLOAT is not among OpenCL 1.2's required formats: ask first.
  const cl_image_format format = {CL_R, CL_FLOAT};
  cl_uint n_formats = 0;
  VR_CL_CHECK(clGetSupportedImageFormats(ctx.context(), CL_MEM_READ_ONLY, CL_MEM_OBJECT_IMAGE3D, 0, nullptr, &n_formats));
  std::vector<cl_image_format> formats(n_formats);
  if (n_formats > 0)
    VR_CL_CHECK(clGetSupportedImageFormats(ctx.context(), CL_MEM_READ_ONLY, CL_MEM_OBJECT_IMAGE3D, n_formats,
                                           formats.data(), nullptr));
  const bool supported = std::any_of(formats.begin(), formats.end(), [&](const cl_image_format& f) {
    return f.image_channel_order == format.image_channel_order && f.image_channel_data_type == format.image_channel_data_type;
  });
  if (!supported)
    throw DeviceLimitError(std::string(what) + ": the device has no 3-D CL_R/CL_FLOAT images (" + dev.name + ")");
  cl_image_desc desc{};
  desc.image_type = CL_MEM_OBJECT_IMAGE3D;
  desc.image_width = width;
  desc.image_height = height;
  desc.image_depth = depth;
  cl_int status = CL_SUCCESS;
  mem_ = MemHandle(clCreateImage(ctx.context(), CL_MEM_READ_ONLY, &format, &desc, nullptr, &status));
  VR_CL_CHECK_STATUS(status, "clCreateImage");
  const size_t origin[3] = {0, 0, 0}, region[3] = {width, height, depth};
  VR_CL_CHECK(clEnqueueWriteImage(ctx.queue(), mem_.get(), CL_TRUE, origin, region, 0, 0, data, 0, nullptr, event));
}

void Buffer::write(const Context& ctx, const void* data, size_t bytes, cl_event* event) const {
  if (bytes == 0) return;
  VR_CL_CHECK(clEnqueueWriteBuffer(ctx.queue(), mem_.get(), CL_TRUE, 0, bytes, data, 0, nullptr, event));
}

void Buffer::read(const Context& ctx, void* data, size_t bytes, cl_event* event) const {
  if (bytes == 0) return;
  VR_CL_CHECK(clEnqueueReadBuffer(ctx.queue(), mem_.get(), CL_TRUE, 0, bytes, data, 0, nullptr, event));
}

}  // namespace vr::cl
