// A volume resident on an OpenCL device: the density buffer, the packed gradient+density
// buffer built by the gradient kernel, and the max gradient norm from the device reduction.
#pragma once
#include <memory>
#include <vector>

#include "cl/runtime.h"
#include "kernels/shared_types.h"
#include "volume/volume.h"

namespace vr {

// Fills the layout struct the kernels read (max_gradient_norm left 0).
gpu::VolumeDesc make_volume_desc(const Volume& volume);

// Per-kernel device times of the last upload, in milliseconds.
struct PreprocessTimes {
  double upload_ms = 0, gradient_ms = 0, norm_ms = 0, macrocell_ms = 0;
};

class DeviceVolume {
 public:
  DeviceVolume(const cl::Context& ctx, const Volume& volume);

  const gpu::VolumeDesc& desc() const { return desc_; }
  float max_gradient_norm() const { return desc_.max_gradient_norm; }
  const cl::Buffer& density() const { return density_; }
  const cl::Buffer& gradient_density() const { return gradient_density_; }
  const PreprocessTimes& times() const { return times_; }
  // Min and max density per macrocell (built on the device), x-fastest over macrocell_dims().
  const std::vector<glm::vec2>& macrocell_min_max() const { return macro_min_max_; }
  glm::ivec3 macrocell_grid() const { return macro_dims_; }
  // Reads the packed (gx, gy, gz, density) buffer back (tests).
  std::vector<float> download_gradient_density() const;

 private:
  const cl::Context& ctx_;
  gpu::VolumeDesc desc_{};
  cl::Buffer density_, gradient_density_, desc_buffer_;
  PreprocessTimes times_;
  glm::ivec3 macro_dims_{1};
  std::vector<glm::vec2> macro_min_max_;
};

}  // namespace vr
