// Validation of render settings and the kernel parameter block.
#include "render/settings.h"

#include <cmath>
#include <string>

#include "util/error.h"

namespace vr {

void validate(const RenderSettings& s, const Volume& v) {
  if (s.width < 1 || s.height < 1 || s.width > kMaxImageSide || s.height > kMaxImageSide)
    throw InputError("image size " + std::to_string(s.width) + "x" + std::to_string(s.height) + " must be within 1.." +
                     std::to_string(kMaxImageSide) + " per side");
  if (!(s.dt > 0.0f) || !std::isfinite(s.dt)) throw InputError("--dt must be positive");
  if (!(s.shadow_dt > 0.0f) || !std::isfinite(s.shadow_dt)) throw InputError("--shadow-dt must be positive");
  const double diagonal = glm::length(glm::dvec3(v.box_size()));
  if (diagonal / s.dt > double(kMaxSamplesPerRay) || diagonal / s.shadow_dt > double(kMaxSamplesPerRay))
    throw InputError("step too small: " + std::to_string(std::llround(diagonal / std::min(s.dt, s.shadow_dt))) +
                     " samples per ray exceeds the limit of " + std::to_string(kMaxSamplesPerRay));
  if (s.shininess < 0 || s.shininess > 4096) throw InputError("--shininess must be an integer in [0, 4096]");
  if (!(s.kappa >= 0.0f)) throw InputError("--kappa must be non-negative");
  if (!(s.early_termination > 0.0f)) throw InputError("--early-termination must be in (0, 1]");
  for (float x : {s.gain, s.gradient_boost, s.ambient})
    if (!std::isfinite(x)) throw InputError("classifier constants must be finite");
}

glm::vec3 light_position(const RenderSettings& s, const Camera& c) {
  return s.light_position ? *s.light_position : c.position + s.light_offset;
}

gpu::RenderParams make_render_params(const RenderSettings& s, const Camera& c, const gpu::VolumeDesc& volume) {
  gpu::RenderParams p{};
  p.volume = volume;
  p.camera = make_camera_desc(c);
  const glm::vec3 l = light_position(s, c);
  p.light_position = {{l.x, l.y, l.z, 0.0f}};
  p.light_color = {{s.light_color.x, s.light_color.y, s.light_color.z, 0.0f}};
  p.dt = s.dt;
  p.shadow_dt = s.shadow_dt;
  p.gain = s.gain;
  p.gradient_boost = s.gradient_boost;
  p.ambient = s.ambient;
  p.kappa = s.kappa;
  p.shininess = s.shininess;
  p.interp = s.interp == Interp::trilinear ? VR_INTERP_TRILINEAR : VR_INTERP_NEAREST;
  p.composite = s.composite == Composite::forward ? VR_COMPOSITE_FORWARD : VR_COMPOSITE_BACKWARD;
  p.shadows = s.shadows == Shadows::rays ? VR_SHADOWS_RAYS : VR_SHADOWS_NONE;
  p.early_termination = s.early_termination;
  return p;
}

}  // namespace vr
