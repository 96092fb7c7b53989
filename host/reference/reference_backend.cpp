// The scalar reference behind the Backend seam (reference_backend.h).
#include "reference/reference_backend.h"

#include <stdexcept>

#include "reference/gradient.h"
#include "reference/raymarch.h"
#include "util/error.h"

namespace vr::reference {

void ReferenceBackend::prepare(const Volume& volume, const RenderSettings&) {
  gradient_density_ = central_difference_gradient(volume);
  max_gradient_norm_ = reference::max_gradient_norm(gradient_density_);
  volume_ = &volume;
}

Frame ReferenceBackend::render(const RenderSettings& settings, const Camera& camera) {
  if (!volume_) throw std::logic_error("ReferenceBackend::render before prepare");
  validate(settings, *volume_);
  if (settings.brick) throw InputError("bricked rendering (--distribute bricks) runs on the OpenCL backend only");
  SampleCounts counts;
  const SampledVolume sampled{*volume_, gradient_density_, max_gradient_norm_, &counts};
  Frame frame;
  frame.rgba = reference::render(sampled, settings, camera);
  frame.samples = {counts.primary, counts.shadow};
  return frame;
}

}  // namespace vr::reference
