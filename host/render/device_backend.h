// The OpenCL kernels behind the Backend seam (scene/backend.h): a DeviceVolume for the prepared
// volume and a DeviceRenderer that keeps compiled programs and per-frame buffers across frames.
#pragma once
#include <memory>

#include "cl/runtime.h"
#include "render/device_volume.h"
#include "render/renderer.h"
#include "scene/backend.h"

namespace vr {

class DeviceBackend final : public Backend {
 public:
  // On a context of the caller's (which must outlive the backend), or on one of its own.
  explicit DeviceBackend(const cl::Context& ctx);
  explicit DeviceBackend(const cl::DeviceInfo& device);

  std::string description() const override;
  void prepare(const Volume& volume, const RenderSettings& settings) override;
  float max_gradient_norm() const override;
  std::vector<glm::vec4> gradient_density() const override;
  Frame render(const RenderSettings& settings, const Camera& camera) override;

  // Device specifics for `compare` and `bench`: the resolved layout, preprocessing and frame times.
  const cl::Context& context() const { return ctx_; }
  const DeviceVolume& volume() const;
  DeviceRenderer& renderer() { return renderer_; }
  // The largest buffer the next prepare() allocates (0: the device's largest allocation); a
  // brick atlas beyond it goes into pages. For tests of the paged layout on small volumes.
  void set_max_buffer_bytes(size_t bytes) { max_buffer_bytes_ = bytes; }

 private:
  std::unique_ptr<cl::Context> owned_;
  const cl::Context& ctx_;
  std::unique_ptr<DeviceVolume> volume_;
  const Volume* host_volume_ = nullptr;
  size_t max_buffer_bytes_ = 0;
  DeviceRenderer renderer_;
};

}  // namespace vr
