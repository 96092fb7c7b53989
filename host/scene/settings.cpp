// Validation of render settings.
#include "scene/settings.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "util/error.h"

namespace vr {

namespace {
// Every float of the settings, named by its flag: one list, checked for finiteness at once (the
// command line refuses non-finite numbers too, app/options.h; this guards settings built in code).
void require_finite(const RenderSettings& s) {
  const CameraSpec& c = s.camera;
  std::vector<std::pair<const char*, float>> values = {
      {"--dt", s.dt}, {"--shadow-dt", s.shadow_dt}, {"--gain", s.gain}, {"--gradient-boost", s.gradient_boost},
      {"--gradient-max", s.gradient_max}, {"--ambient", s.ambient}, {"--kappa", s.kappa},
      {"--early-termination", s.early_termination}, {"--opacity-unit-distance", s.opacity_unit_distance},
      {"--diffuse", s.diffuse}, {"--specular", s.specular}, {"--iso", s.iso_value}, {"--fov", c.fov_degrees}};
  auto add3 = [&](const char* name, const std::optional<glm::vec3>& p) {
    if (p)
      for (int a = 0; a < 3; ++a) values.emplace_back(name, (*p)[a]);
  };
  add3("--light", s.light_position);
  add3("--light-offset", s.light_offset);
  add3("--light-color", s.light_color);
  add3("--camera-pos", c.position);
  add3("--look-at", c.look_at);
  add3("--up", c.up);
  for (const auto& o : {std::pair{"--ortho-height", c.ortho_height}, std::pair{"--azimuth", c.azimuth},
                        std::pair{"--elevation", c.elevation}, std::pair{"--distance", c.distance}})
    if (o.second) values.emplace_back(o.first, *o.second);
  for (const auto& clip : s.clips) {
    values.emplace_back("--clip", clip.min);
    values.emplace_back("--clip", clip.max);
  }
  for (const auto& [name, x] : values)
    if (!std::isfinite(x)) throw InputError(std::string(name) + " must be finite");
}
}  // namespace

void validate(const RenderSettings& s, const Volume& v) {
  require_finite(s);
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
  if (!(s.early_termination > 0.0f && s.early_termination <= 1.0f))
    throw InputError("--early-termination must be in (0, 1] (1: no early termination)");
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
  if (s.storage == Storage::bricks && s.density_fetch == DensityFetch::image)
    throw InputError("--storage bricks and --density-fetch image exclude each other (bricks read densities from "
                     "their atlas buffer, not from a 3-D image)");
  if (s.depth && s.blend == Blend::composite && s.composite == Composite::backward)
    throw InputError("depth output needs --composite forward (back-to-front compositing cannot tell where the "
                     "opacity from the front reaches --depth-threshold)");
  if (s.depth && s.blend == Blend::composite && s.depth_threshold > s.early_termination)
    throw InputError("--depth-threshold must not exceed --early-termination (the ray stops before reaching it)");
  if (s.preintegrate && !(s.classifier == Classifier::tf && s.blend == Blend::composite))
    throw InputError("--preintegrate needs --classifier tf with --blend composite (it integrates a 1-D transfer "
                     "function along each ray segment; the report classifier and MIP, MinIP, average and isosurface "
                     "have no pre-integrated form)");
  if (s.preintegrate && s.brick)
    throw InputError("--preintegrate with --distribute bricks is not supported yet (a segment between two bricks' "
                     "samples belongs to neither)");
  for (const auto& c : s.clips)
    if (c.axis < 0 || c.axis > 2 || !(c.min <= c.max)) throw InputError("--clip needs AXIS:MIN:MAX with MIN <= MAX");
}

}  // namespace vr
