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
  double upload_ms = 0, gradient_ms = 0, norm_ms = 0;
};

class DeviceVolume {
 public:
  DeviceVolume(const cl::Context& ctx, const Volume& volume);

  const gpu::VolumeDesc& desc() const { return desc_; }
  float max_gradient_norm() const { return desc_.max_gradient_norm; }
  const cl::Buffer& density() const { return density_; }
  const cl::Buffer& gradient_density() const { return gradient_density_; }
  const PreprocessTimes& times() const { return times_; }
  // Reads the packed (gx, gy, gz, density) buffer back (tests).
  std::vector<float> download_gradient_density() const;

 private:
  const cl::Context& ctx_;
  gpu::VolumeDesc desc_{};
  cl::Buffer density_, gradient_density_, desc_buffer_;
  PreprocessTimes times_;
};

}  // namespace vr
