// Validation of render settings.
#include "scene/settings.h"

#include <algorithm>
#include <cmath>
#include <limits>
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
  if (!(s.gradient_max >= 0.0f) || !std::isfinite(s.gradient_max))
    throw InputError("--gradient-max must be finite and non-negative (0: the volume's own largest gradient norm)");
  if (!(s.early_termination > 0.0f)) throw InputError("--early-termination must be in (0, 1]");
  for (float x : {s.gain, s.gradient_boost, s.ambient, s.diffuse, s.specular})
    if (!std::isfinite(x)) throw InputError("classifier constants must be finite");
  if (s.specular_power < 0 || s.specular_power > 4096) throw InputError("--specular-power must be an integer in [0, 4096]");
  if (!(s.opacity_unit_distance > 0.0f) || !std::isfinite(s.opacity_unit_distance))
    throw InputError("--opacity-unit-distance must be positive");
  if (s.lut_size < kMinLutSize || s.lut_size > kMaxLutSize) throw InputError("--lut-size out of range");
  if (s.classifier == Classifier::tf && !s.tf) throw InputError("--classifier tf needs a transfer function");
  if (!std::isfinite(s.iso_value)) throw InputError("--iso must be finite");
  if (s.frame_index < 0) throw InputError("frame index must be non-negative");
  if (s.light_volume_max_dim < 2 || s.light_volume_max_dim > 1024) throw InputError("--light-volume-size must be in [2, 1024]");
  if (!(s.depth_threshold > 0.0f && s.depth_threshold <= 1.0f)) throw InputError("--depth-threshold must be in (0, 1]");
  if (s.depth && s.blend == Blend::composite && s.composite == Composite::backward)
    throw InputError("depth output needs --composite forward (back-to-front compositing cannot tell where the "
                     "opacity from the front reaches --depth-threshold)");
  if (s.depth && s.blend == Blend::composite && s.depth_threshold > s.early_termination)
    throw InputError("--depth-threshold must not exceed --early-termination (the ray stops before reaching it)");
  for (const auto& c : s.clips)
    if (c.axis < 0 || c.axis > 2 || !(c.min <= c.max)) throw InputError("--clip needs AXIS:MIN:MAX with MIN <= MAX");
}

}  // namespace vr
