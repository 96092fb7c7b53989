// The default device rule (cl::default_device_before): kind first, then PoCL, then platform
// name, whatever order the ICD loader lists the platforms in.
#include <algorithm>
#include <vector>

#include <catch2/catch.hpp>

#include "cl/runtime.h"

using vr::cl::DeviceInfo;

namespace {
DeviceInfo fake(int platform_index, const char* platform, cl_device_type type, int device_index = 0) {
  DeviceInfo d;
  d.platform_index = platform_index;
  d.platform_name = platform;
  d.type = type;
  d.device_index = device_index;
  return d;
}
std::string pick(std::vector<DeviceInfo> all) {
  const DeviceInfo& d = *std::min_element(all.begin(), all.end(), vr::cl::default_device_before);
  return d.platform_name + "/" + std::to_string(d.device_index);
}
}  // namespace

TEST_CASE("the default device: a GPU, else PoCL among CPUs, else by platform name, in any listing order", "[select]") {
  const DeviceInfo pocl = fake(0, "Portable Computing Language", CL_DEVICE_TYPE_CPU);
  const DeviceInfo rusticl = fake(1, "rusticl", CL_DEVICE_TYPE_CPU);
  const DeviceInfo nvidia = fake(2, "NVIDIA CUDA", CL_DEVICE_TYPE_GPU);
  const DeviceInfo amd = fake(3, "AMD Accelerated Parallel Processing", CL_DEVICE_TYPE_GPU);
  const DeviceInfo accel = fake(4, "Accelerator", CL_DEVICE_TYPE_ACCELERATOR);
  // Both CPUs: PoCL, listed first or last.
  CHECK(pick({pocl, rusticl}) == "Portable Computing Language/0");
  CHECK(pick({rusticl, pocl}) == "Portable Computing Language/0");
  // A GPU beats every CPU; two GPU platforms go by name.
  CHECK(pick({pocl, rusticl, nvidia}) == "NVIDIA CUDA/0");
  CHECK(pick({nvidia, pocl, amd}) == "AMD Accelerated Parallel Processing/0");
  CHECK(pick({amd, nvidia}) == pick({nvidia, amd}));
  // CPUs beat other kinds; two devices of one platform go by index.
  CHECK(pick({accel, rusticl}) == "rusticl/0");
  CHECK(pick({fake(1, "rusticl", CL_DEVICE_TYPE_CPU, 1), rusticl}) == "rusticl/0");
  CHECK(pick({accel}) == "Accelerator/0");
}
