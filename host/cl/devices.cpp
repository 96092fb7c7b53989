// Platforms and devices: discovery, the device rule, selection, the context and its queue.
#include "cl/runtime.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <tuple>

namespace vr::cl {
namespace {

const char* kNoPlatformHint =
    "install an OpenCL driver (on Debian: scripts/setup.sh, or apt-get install pocl-opencl-icd) "
    "or run with --backend reference";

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
  VR_CL_CHECK_STATUS(status, "clGetPlatformIDs");
  std::vector<cl_platform_id> platforms(n_platforms);
  VR_CL_CHECK(clGetPlatformIDs(n_platforms, platforms.data(), nullptr));

  std::vector<DeviceInfo> out;
  for (cl_uint p = 0; p < n_platforms; ++p) {
    cl_uint n_devices = 0;
    const cl_int st = clGetDeviceIDs(platforms[p], CL_DEVICE_TYPE_ALL, 0, nullptr, &n_devices);
    if (st == CL_DEVICE_NOT_FOUND || n_devices == 0) continue;  // platforms without devices are skipped
    VR_CL_CHECK_STATUS(st, "clGetDeviceIDs");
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
  VR_CL_CHECK_STATUS(status, "clCreateContext");
  queue_ = QueueHandle(clCreateCommandQueue(context_.get(), device.device, CL_QUEUE_PROFILING_ENABLE, &status));
  VR_CL_CHECK_STATUS(status, "clCreateCommandQueue");
}

void Context::finish() const { VR_CL_CHECK(clFinish(queue_.get())); }

}  // namespace vr::cl
