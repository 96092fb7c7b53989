// Thin RAII layer over the OpenCL 1.2 C API: handles, device discovery and selection, a
// context with one profiling-enabled in-order queue, typed buffers, programs and kernels.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "cl/check.h"

namespace vr::cl {

// Reference-counted OpenCL object: released once, movable, not copyable.
template <typename T, cl_int (*Release)(T)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(T h) : h_(h) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      h_ = std::exchange(o.h_, nullptr);
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (h_) VR_CL_CHECK_DTOR(Release(h_));
    h_ = nullptr;
  }
  T get() const { return h_; }
  explicit operator bool() const { return h_ != nullptr; }

 private:
  T h_ = nullptr;
};

using ContextHandle = Handle<cl_context, clReleaseContext>;
using QueueHandle = Handle<cl_command_queue, clReleaseCommandQueue>;
using MemHandle = Handle<cl_mem, clReleaseMemObject>;
using ProgramHandle = Handle<cl_program, clReleaseProgram>;
using KernelHandle = Handle<cl_kernel, clReleaseKernel>;
using EventHandle = Handle<cl_event, clReleaseEvent>;

// A byte count as device-limit messages state it: "409.7 MiB".
std::string format_mib(cl_ulong bytes);

// What `volrender devices` lists about one device.
struct DeviceInfo {
  int platform_index = 0;
  int device_index = 0;
  cl_platform_id platform = nullptr;
  cl_device_id device = nullptr;
  std::string platform_name, platform_vendor, platform_version;
  std::string name, vendor, version, driver_version;
  cl_device_type type = 0;
  cl_uint compute_units = 0;
  cl_ulong global_mem = 0, max_alloc = 0, local_mem = 0;
  size_t max_work_group_size = 0;
  size_t max_work_item[3] = {1, 1, 1};  // CL_DEVICE_MAX_WORK_ITEM_SIZES, x y z
  bool image_support = false;
  size_t image3d_max[3] = {0, 0, 0};  // width, height, depth
  std::string type_name() const;  // "GPU", "CPU", "ACCELERATOR", ...
};

// Every device of every platform (platforms without devices contribute nothing).
std::vector<DeviceInfo> list_devices();
// The same, but none at all throws NoDeviceError saying what to install.
std::vector<DeviceInfo> list_devices_or_throw();

// How the user picks a device. Empty strings mean "not given"; the environment variables
// VOLRENDER_PLATFORM / VOLRENDER_DEVICE fill them in (see resolve_from_environment()).
struct DeviceSelector {
  std::string platform;  // platform index, or case-insensitive substring of its name or vendor
  std::string device;    // device index within the platform, or substring of its name
  void fill_from_environment();
};

// The devices of the platforms `platform` names (index, or case-insensitive substring of the
// name or vendor; empty: every platform), or NoDeviceError.
std::vector<DeviceInfo> platform_devices(const std::string& platform);

// Default (no device given): a GPU, else a CPU device, else any device; among several of that
// kind, PoCL's first, then the others by platform name, then device index. The rule does not
// depend on the order the ICD loader lists platforms in (it reads /etc/OpenCL/vendors in
// directory order), so the same machine always picks the same device: PoCL where it and
// rusticl on llvmpipe are both CPUs. Throws NoDeviceError with a hint when nothing matches.
DeviceInfo select_device(const DeviceSelector& selector);
// The default rule's order: true when `a` is preferred to `b`.
bool default_device_before(const DeviceInfo& a, const DeviceInfo& b);

// A context on one device with one in-order, profiling-enabled queue.
class Context {
 public:
  explicit Context(const DeviceInfo& device);
  const DeviceInfo& device() const { return device_; }
  cl_context context() const { return context_.get(); }
  cl_command_queue queue() const { return queue_.get(); }
  void finish() const;

 private:
  DeviceInfo device_;
  ContextHandle context_;
  QueueHandle queue_;
};

// Untyped device buffer. Sizes are checked against the device's limits before allocating, so an
// oversized request gives a DeviceLimitError naming the sizes, not a driver status.
class Buffer {
 public:
  Buffer() = default;
  Buffer(const Context& ctx, size_t bytes, cl_mem_flags flags = CL_MEM_READ_WRITE, const char* what = "buffer");
  cl_mem get() const { return mem_.get(); }
  size_t bytes() const { return bytes_; }
  // Blocking transfers; the returned event (if asked for) carries the profiling times.
  void write(const Context& ctx, const void* data, size_t bytes, cl_event* event = nullptr) const;
  void read(const Context& ctx, void* data, size_t bytes, cl_event* event = nullptr) const;

 private:
  MemHandle mem_;
  size_t bytes_ = 0;
};

// A read-only 3-D image of one float channel (CL_R, CL_FLOAT), filled from host memory: what
// the ray marcher samples with the device's own filtering when densities are fetched from an
// image. Checks image support and the device's 3-D image limits first (DeviceLimitError).
class Image3D {
 public:
  Image3D() = default;
  Image3D(const Context& ctx, size_t width, size_t height, size_t depth, const float* data, const char* what = "image",
          cl_event* event = nullptr);
  cl_mem get() const { return mem_.get(); }

 private:
  MemHandle mem_;
};

// An OpenCL program assembled from embedded kernel files (see kernel_source.h). Its binary is
// kept in the kernel binary cache (program_cache.h, in program_cache_dir()) and taken from there
// when the same text, options and device come again; a missing, corrupt or refused entry means a
// build from source, which reports errors exactly as without a cache.
class Program {
 public:
  // `files` are kernel file names in order, e.g. {"shared_types.h", "common.cl", "gradient.cl"};
  // `defines` are prepended as "#define NAME VALUE" lines.
  Program(const Context& ctx, const std::vector<std::string>& files,
          const std::vector<std::pair<std::string, std::string>>& defines = {},
          const std::string& options = "");
  // `source` as it is, with the cache in `cache_dir` ("" turns it off) rather than the
  // environment's; `what` names the program in a build error. For tests and tools.
  static Program from_source(const Context& ctx, const std::string& source, const std::string& options,
                             const std::string& cache_dir, const std::string& what = "program");
  cl_program get() const { return program_.get(); }
  // True when the binary came from the cache, false when it was compiled from source.
  bool from_cache() const { return from_cache_; }

 private:
  Program() = default;
  void build(const Context& ctx, const std::string& source, const std::string& options, const std::string& cache_dir,
             const std::string& what);
  ProgramHandle program_;
  bool from_cache_ = false;
};

class Kernel {
 public:
  Kernel(const Program& program, const char* name);
  cl_kernel get() const { return kernel_.get(); }
  const std::string& name() const { return name_; }
  template <typename T>
  void set_arg(cl_uint index, const T& value) {
    VR_CL_CHECK(clSetKernelArg(kernel_.get(), index, sizeof(T), &value));
  }
  void set_arg(cl_uint index, const Buffer& buffer) { set_arg(index, buffer.get()); }
  void set_local_arg(cl_uint index, size_t bytes) {
    VR_CL_CHECK(clSetKernelArg(kernel_.get(), index, bytes, nullptr));
  }
  // Enqueue with a global size rounded up to a multiple of `local` (kernels guard the extra
  // work-items). `local` is checked against the device and kernel limits first.
  void launch(const Context& ctx, cl_uint dims, const size_t* global, const size_t* local,
              cl_event* event = nullptr, const size_t* offset = nullptr) const;

 private:
  KernelHandle kernel_;
  std::string name_;
};

// Device time of a profiled command in milliseconds (END - START), after waiting for it. Takes
// ownership of the event and releases it, so a timed enqueue is `ms = event_milliseconds(ev)`.
double event_milliseconds(cl_event event);

}  // namespace vr::cl
