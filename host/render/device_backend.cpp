#include "render/device_backend.h"

#include <stdexcept>

namespace vr {

DeviceBackend::DeviceBackend(const cl::Context& ctx) : ctx_(ctx), renderer_(ctx_) {}

DeviceBackend::DeviceBackend(const cl::DeviceInfo& device)
    : owned_(std::make_unique<cl::Context>(device)), ctx_(*owned_), renderer_(ctx_) {}

std::string DeviceBackend::description() const {
  return ctx_.device().name + " (" + ctx_.device().platform_name + ")";
}

void DeviceBackend::prepare(const Volume& volume, const RenderSettings& settings) {
  volume_.reset();  // the previous volume's device memory goes before the next one's
  // Media reads no gradient: automatic gradients are then taken on the fly, which spares the
  // gradient pass (half the device work of preparing the plume, scripts/kernel_instructions.sh)
  // and 16 of 20 bytes a voxel; another classifier on the same volume still renders, from the
  // density.
  const GradientStorage gradients = settings.gradients == GradientStorage::automatic && settings.classifier == Classifier::media
                                        ? GradientStorage::on_the_fly
                                        : settings.gradients;
  volume_ = std::make_unique<DeviceVolume>(ctx_, volume, gradients, settings.density_fetch, 0, settings.storage,
                                           max_buffer_bytes_);
  host_volume_ = &volume;
}

const DeviceVolume& DeviceBackend::volume() const {
  if (!volume_) throw std::logic_error("DeviceBackend used before prepare");
  return *volume_;
}

float DeviceBackend::max_gradient_norm() const { return volume().max_gradient_norm(); }

std::vector<glm::vec4> DeviceBackend::gradient_density() const {
  const std::vector<float> packed = volume().download_gradient_density();
  std::vector<glm::vec4> out(packed.size() / 4);
  for (size_t i = 0; i < out.size(); ++i)
    out[i] = {packed[4 * i], packed[4 * i + 1], packed[4 * i + 2], packed[4 * i + 3]};
  return out;
}

Frame DeviceBackend::render(const RenderSettings& settings, const Camera& camera) {
  validate(settings, *host_volume_);
  Frame frame;
  frame.rgba = renderer_.render(volume(), settings, camera);
  const FrameTimes& t = renderer_.last_times();
  frame.samples = {t.primary_samples, t.shadow_samples};
  return frame;
}

}  // namespace vr
