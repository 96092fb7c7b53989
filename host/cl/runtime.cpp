// Device discovery and selection, context/queue, buffers, program assembly and kernel launch.
#include "cl/runtime.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <sstream>
#include <tuple>

#include "cl/kernel_source.h"
#include "cl/program_cache.h"

namespace vr::cl {
namespace {

std::string platform_string(cl_platform_id p, cl_platform_info what) {
  size_t n = 0;
  VR_CL_CHECK(clGetPlatformInfo(p, what, 0, nullptr, &n));
  std::string s(n, '\0');
  VR_CL_CHECK(clGetPlatformInfo(p, what, n, s.data(), nullptr));
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::string device_string(cl_device_id d, cl_device_info what) {
  size_t n = 0;
  VR_CL_CHECK(clGetDeviceInfo(d, what, 0, nullptr, &n));
  std::string s(n, '\0');
  VR_CL_CHECK(clGetDeviceInfo(d, what, n, s.data(), nullptr));
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

template <typename T>
T device_value(cl_device_id d, cl_device_info what) {
  T v{};
  VR_CL_CHECK(clGetDeviceInfo(d, what, sizeof(T), &v, nullptr));
  return v;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() < 6 && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string mib(cl_ulong bytes) {
  std::ostringstream ss;
  ss.precision(1);
  ss << std::fixed << double(bytes) / (1024.0 * 1024.0) << " MiB";
  return ss.str();
}

// A program built from the cache entry at `path`, or an empty handle when there is no valid
// entry for `key` or the driver refuses it (another driver build, a binary it cannot load): the
// caller then builds from source, so a bad entry costs one compile and never an error.
ProgramHandle program_from_cache(const Context& ctx, const std::string& path, const Digest& key,
                                 const std::string& options) {
  std::optional<CacheEntry> entry;
  try {
    entry = read_cache_entry(path);
  } catch (const std::exception&) {
    return {};  // e.g. no memory for a huge entry: build from source
  }
  if (!entry || entry->key != key || entry->binary.empty()) return {};
  const cl_device_id dev = ctx.device().device;
  const size_t bytes = entry->binary.size();
  const unsigned char* data = entry->binary.data();
  cl_int binary_status = CL_SUCCESS, status = CL_SUCCESS;
  ProgramHandle program(clCreateProgramWithBinary(ctx.context(), 1, &dev, &bytes, &data, &binary_status, &status));
  if (status != CL_SUCCESS || binary_status != CL_SUCCESS || !program) return {};
  if (clBuildProgram(program.get(), 1, &dev, options.c_str(), nullptr, nullptr) != CL_SUCCESS) return {};
  return program;
}

// Saves a freshly built program's binary. Best effort, so no VR_CL_CHECK: the program already
// works, and a driver that gives no binary or a directory we cannot write only costs the next
// run a compile.
void store_in_cache(cl_program program, const std::string& path, const Digest& key) noexcept {
  try {
    size_t bytes = 0;
    if (clGetProgramInfo(program, CL_PROGRAM_BINARY_SIZES, sizeof(bytes), &bytes, nullptr) != CL_SUCCESS ||
        bytes == 0)
      return;
    CacheEntry entry{key, std::vector<unsigned char>(bytes)};
    unsigned char* data = entry.binary.data();
    if (clGetProgramInfo(program, CL_PROGRAM_BINARIES, sizeof(data), &data, nullptr) != CL_SUCCESS) return;
    write_cache_entry(path, entry);
  } catch (...) {
    // Out of memory for the copy: skip the entry.
  }
}

const char* kNoPlatformHint =
    "install an OpenCL driver (on Debian: scripts/setup.sh, or apt-get install pocl-opencl-icd) "
    "or run with --backend reference";

}  // namespace

std::string DeviceInfo::type_name() const {
  std::string s;
  if (type & CL_DEVICE_TYPE_GPU) s += "GPU";
  if (type & CL_DEVICE_TYPE_CPU) s += s.empty() ? "CPU" : "|CPU";
  if (type & CL_DEVICE_TYPE_ACCELERATOR) s += s.empty() ? "ACCELERATOR" : "|ACCELERATOR";
  if (s.empty()) s = "OTHER";
  return s;
}

std::vector<DeviceInfo> list_devices() {
  cl_uint n_platforms = 0;
  const cl_int status = clGetPlatformIDs(0, nullptr, &n_platforms);
  // The ICD loader reports "no platform" as CL_PLATFORM_NOT_FOUND_KHR (-1001).
  if (status == -1001 || n_platforms == 0) return {};
  VR_CL_CHECK(status);
  std::vector<cl_platform_id> platforms(n_platforms);
  VR_CL_CHECK(clGetPlatformIDs(n_platforms, platforms.data(), nullptr));

  std::vector<DeviceInfo> out;
  for (cl_uint p = 0; p < n_platforms; ++p) {
    cl_uint n_devices = 0;
    const cl_int st = clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, 0, nullptr, &n_devices);
    if (st == CL_DEVICE_NOT_FOUND || n_devices == 0) continue;  // platforms without devices are skipped
    VR_CL_CHECK(st);
    std::vector<cl_device_id> devices(n_devices);
    VR_CL_CHECK(clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, n_devices, devices.data(), nullptr));
    for (cl_uint d = 0; d < n_devices; ++d) {
      DeviceInfo info;
      info.platform_index = int(p);
      info.device_index = int(d);
      info.platform = platforms[p];
      info.device = devices[d];
      info.platform_name = platform_string(platforms[p], CL_PLATFORM_NAME);
      info.platform_vendor = platform_string(platforms[p], CL_PLATFORM_VENDOR);
      info.platform_version = platform_string(platforms[p], CL_PLATFORM_VERSION);
      info.name = device_string(devices[d], CL_DEVICE_NAME);
      info.vendor = device_string(devices[d], CL_DEVICE_VENDOR);
      info.version = device_string(devices[d], CL_DEVICE_VERSION);
      info.driver_version = device_string(devices[d], CL_DRIVER_VERSION);
      info.type = device_value<cl_device_type>(devices[d], CL_DEVICE_TYPE);
      info.compute_units = device_value<cl_uint>(devices[d], CL_DEVICE_MAX_COMPUTE_UNITS);
      info.global_mem = device_value<cl_ulong>(devices[d], CL_DEVICE_GLOBAL_MEM_SIZE);
      info.max_alloc = device_value<cl_ulong>(devices[d], CL_DEVICE_MAX_MEM_ALLOC_SIZE);
      info.local_mem = device_value<cl_ulong>(devices[d], CL_DEVICE_LOCAL_MEM_SIZE);
      info.max_work_group_size = device_value<size_t>(devices[d], CL_DEVICE_MAX_WORK_GROUP_SIZE);
      {
        const cl_uint item_dims = device_value<cl_uint>(devices[d], CL_DEVICE_MAX_WORK_ITEM_DIMENSIONS);
        std::vector<size_t> items(std::max<cl_uint>(item_dims, 3), 1);
        VR_CL_CHECK(clGetDeviceInfo(devices[d], CL_DEVICE_MAX_WORK_ITEM_SIZES, sizeof(size_t) * item_dims, items.data(),
                                    nullptr));
        for (int a = 0; a < 3; ++a) info.max_work_item[a] = std::max<size_t>(1, items[size_t(a)]);
      }
      info.image_support = device_value<cl_bool>(devices[d], CL_DEVICE_IMAGE_SUPPORT) == CL_TRUE;
      if (info.image_support) {
        info.image3d_max[0] = device_value<size_t>(devices[d], CL_DEVICE_IMAGE3D_MAX_WIDTH);
        info.image3d_max[1] = device_value<size_t>(devices[d], CL_DEVICE_IMAGE3D_MAX_HEIGHT);
        info.image3d_max[2] = device_value<size_t>(devices[d], CL_DEVICE_IMAGE3D_MAX_DEPTH);
      }
      out.push_back(std::move(info));
    }
  }
  return out;
}

void DeviceSelector::fill_from_environment() {
  if (platform.empty())
    if (const char* e = std::getenv("VOLRENDER_PLATFORM")) platform = e;
  if (device.empty())
    if (const char* e = std::getenv("VOLRENDER_DEVICE")) device = e;
}

std::vector<DeviceInfo> list_devices_or_throw() {
  auto all = list_devices();
  if (all.empty()) throw NoDeviceError(std::string("no OpenCL platform with a device found: ") + kNoPlatformHint);
  return all;
}

std::vector<DeviceInfo> platform_devices(const std::string& platform) {
  const auto all = list_devices_or_throw();
  if (platform.empty()) return all;
  std::vector<DeviceInfo> candidates;
  if (is_index(platform)) {
    const int want = std::atoi(platform.c_str());
    for (const auto& d : all)
      if (d.platform_index == want) candidates.push_back(d);
    if (candidates.empty())
      throw NoDeviceError("OpenCL platform index " + platform + " does not exist or has no device (see `volrender devices`)");
  } else {
    const std::string want = lower(platform);
    for (const auto& d : all)
      if (lower(d.platform_name).find(want) != std::string::npos || lower(d.platform_vendor).find(want) != std::string::npos)
        candidates.push_back(d);
    if (candidates.empty())
      throw NoDeviceError("no OpenCL platform matches '" + platform + "' (see `volrender devices`)");
  }
  return candidates;
}

DeviceInfo select_device(const DeviceSelector& sel) {
  const std::vector<DeviceInfo> candidates = platform_devices(sel.platform);

  // Filter by device.
  if (!sel.device.empty()) {
    std::vector<DeviceInfo> picked;
    if (is_index(sel.device)) {
      const int want = std::atoi(sel.device.c_str());
      // An index counts within the chosen platform (the first one that has enough devices).
      for (const auto& d : candidates)
        if (d.device_index == want) picked.push_back(d);
      if (picked.empty())
        throw NoDeviceError("OpenCL device index " + sel.device + " is out of range (see `volrender devices`)");
    } else {
      const std::string want = lower(sel.device);
      for (const auto& d : candidates)
        if (lower(d.name).find(want) != std::string::npos) picked.push_back(d);
      if (picked.empty()) throw NoDeviceError("no OpenCL device matches '" + sel.device + "' (see `volrender devices`)");
    }
    return picked.front();
  }
  return *std::min_element(candidates.begin(), candidates.end(), default_device_before);
}

bool default_device_before(const DeviceInfo& a, const DeviceInfo& b) {
  auto kind = [](const DeviceInfo& d) { return d.type & CL_DEVICE_TYPE_GPU ? 0 : d.type & CL_DEVICE_TYPE_CPU ? 1 : 2; };
  auto not_pocl = [](const DeviceInfo& d) { return d.platform_name != "Portable Computing Language"; };
  return std::make_tuple(kind(a), not_pocl(a), a.platform_name, a.platform_index, a.device_index) <
         std::make_tuple(kind(b), not_pocl(b), b.platform_name, b.platform_index, b.device_index);
}

Context::Context(const DeviceInfo& device) : device_(device) {
  cl_int status = CL_SUCCESS;
  const cl_context_properties props[] = {CL_CONTEXT_PLATFORM, cl_context_properties(device.platform), 0};
  context_ = ContextHandle(clCreateContext(props, 1, &device.device, nullptr, nullptr, &status));
  VR_CL_CHECK(status);
  queue_ = QueueHandle(clCreateCommandQueue(context_.get(), device.device, CL_QUEUE_PROFILING_ENABLE, &status));
  VR_CL_CHECK(status);
}

void Context::finish() const { VR_CL_CHECK(clFinish(queue_.get())); }

namespace {
// Refuses an allocation the device cannot make, before asking the driver (DeviceLimitError).
void check_allocation(const DeviceInfo& dev, size_t bytes, const char* what) {
  if (bytes > dev.max_alloc)
    throw DeviceLimitError(std::string(what) + " needs " + mib(bytes) + " but the device's largest allocation is " +
                           mib(dev.max_alloc) + " (" + dev.name + ")");
  if (bytes > dev.global_mem)
    throw DeviceLimitError(std::string(what) + " needs " + mib(bytes) + " but the device has " + mib(dev.global_mem) +
                           " of global memory (" + dev.name + ")");
}
}  // namespace

Buffer::Buffer(const Context& ctx, size_t bytes, cl_mem_flags flags, const char* what) : bytes_(bytes) {
  const auto& dev = ctx.device();
  check_allocation(dev, bytes, what);
  cl_int status = CL_SUCCESS;
  // A zero-sized buffer is invalid in OpenCL; keep one word so empty inputs still bind.
  mem_ = MemHandle(clCreateBuffer(ctx.context(), flags, std::max<size_t>(bytes, 16), nullptr, &status));
  VR_CL_CHECK(status);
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
  VR_CL_CHECK(status);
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

Program::Program(const Context& ctx, const std::vector<std::string>& files,
                 const std::vector<std::pair<std::string, std::string>>& defines, const std::string& options) {
  // Fixed assembly order: generated defines, then each file, with #line so the build log points
  // into the right file. No device-side #include, so the binary can live anywhere.
  std::string source;
  for (const auto& [name, value] : defines) source += "#define " + name + " " + value + "\n";
  std::string names;
  for (const auto& f : files) {
    source += "#line 1 \"" + f + "\"\n" + kernel_source(f) + "\n";
    names += (names.empty() ? "" : ", ") + f;
  }
  build(ctx, source, options, program_cache_dir(), names);
}

Program Program::from_source(const Context& ctx, const std::string& source, const std::string& options,
                             const std::string& cache_dir, const std::string& what) {
  Program program;
  program.build(ctx, source, options, cache_dir, what);
  return program;
}

void Program::build(const Context& ctx, const std::string& source, const std::string& options,
                    const std::string& cache_dir, const std::string& what) {
  cl_device_id dev = ctx.device().device;
  const std::string opts = "-cl-std=CL1.2 " + options;

  // From the cache: the key covers everything the binary depends on (text, options, compiler).
  std::string entry_path;
  Digest key{};
  if (!cache_dir.empty()) {
    key = program_cache_key(device_identity(ctx.device()), opts, source);
    entry_path = cache_entry_path(cache_dir, key);
    program_ = program_from_cache(ctx, entry_path, key, opts);
    from_cache_ = bool(program_);
    if (from_cache_) return;
  }

  // From source; a failure is reported as it always was, whatever the cache held.
  const char* text = source.c_str();
  const size_t length = source.size();
  cl_int status = CL_SUCCESS;
  program_ = ProgramHandle(clCreateProgramWithSource(ctx.context(), 1, &text, &length, &status));
  VR_CL_CHECK(status);
  status = clBuildProgram(program_.get(), 1, &dev, opts.c_str(), nullptr, nullptr);
  if (status != CL_SUCCESS) {
    size_t n = 0;
    std::string log;
    if (clGetProgramBuildInfo(program_.get(), dev, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n) == CL_SUCCESS && n > 1) {
      log.resize(n);
      clGetProgramBuildInfo(program_.get(), dev, CL_PROGRAM_BUILD_LOG, n, log.data(), nullptr);
      while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    }
    throw BuildError("OpenCL kernel build failed (" + error_name(status) + ") for " + what + " on " +
                         ctx.device().name,
                     log);
  }
  // Written (or a bad entry overwritten) only after a successful build.
  if (!entry_path.empty()) store_in_cache(program_.get(), entry_path, key);
}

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
