#include "render/frame.h"

#include "reference/gradient.h"
#include "reference/raymarch.h"
#include "render/device_volume.h"
#include "render/renderer.h"

namespace vr {

Image render_frame_reference(const Volume& volume, const RenderSettings& settings, const Camera& camera) {
  validate(settings, volume);
  const auto gd = reference::central_difference_gradient(volume);
  const reference::SampledVolume sv{volume, gd, reference::max_gradient_norm(gd)};
  return reference::render(sv, settings, camera);
}

Image render_frame_device(const cl::Context& ctx, const Volume& volume, const RenderSettings& settings,
                          const Camera& camera) {
  validate(settings, volume);
  const DeviceVolume dv(ctx, volume, settings.gradients, settings.density_fetch);
  DeviceRenderer renderer(ctx);
  return renderer.render(dv, settings, camera);
}

}  // namespace vr
