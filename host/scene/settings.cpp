// Validation of render settings.
#include "scene/settings.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "scene/colormaps.h"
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
  add3("--light-dir", s.light_direction);
  add3("--absorb", s.media.absorb);
  add3("--scatter", s.media.scatter);
  values.insert(values.end(), {{"--phase-g", s.media.phase_g},
                               {"--emission-scale", s.media.emission_scale},
                               {"--emission-range", s.media.emission_range.x},
                               {"--emission-range", s.media.emission_range.y},
                               {"--blackbody-kelvin", s.media.blackbody_kelvin.x},
                               {"--blackbody-kelvin", s.media.blackbody_kelvin.y}});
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
// --light-dir, and --classifier media's coefficients, emission and the modes it does not take.
void validate_media(const RenderSettings& s, const Volume& v) {
  if (s.light_direction && !(glm::length(*s.light_direction) > 0.0f))
    throw InputError("--light-dir must be a non-zero vector (towards the light)");
  if (s.light_direction && (s.headlight || s.light_position))
    throw InputError("--light-dir excludes --light and --headlight (one light: directional or a point)");
  if (s.classifier != Classifier::media) return;
  const RenderSettings::Media& m = s.media;
  for (int a = 0; a < 3; ++a)
    if (!(m.absorb[a] >= 0.0f) || !(m.scatter[a] >= 0.0f))
      throw InputError("--absorb and --scatter must be non-negative (per unit density per world unit)");
  if (!(m.phase_g > -1.0f && m.phase_g < 1.0f)) throw InputError("--phase-g must be in (-1, 1) (0: isotropic)");
  if (!(m.emission_scale >= 0.0f)) throw InputError("--emission-scale must be non-negative");
  if (!(m.emission_range.x < m.emission_range.y))
    throw InputError("--emission-range LO,HI needs LO < HI");
  if (!(m.blackbody_kelvin.x > 0.0f && m.blackbody_kelvin.y > 0.0f))
    throw InputError("--blackbody-kelvin K0,K1 must be positive temperatures");
  if (m.emission_map != "blackbody" && !find_colormap(m.emission_map))
    throw InputError("--emission-map " + m.emission_map + ": expected blackbody or a colormap preset (" +
                     colormap_names_joined(", ") + ")");
  if (!m.emission.empty() && !v.find_channel(m.emission))
    throw InputError("--emission " + m.emission + ": the volume has no such channel (its channels: " +
                     v.channel_names() + ")");
  if (s.blend != Blend::composite)
    throw InputError("--classifier media needs --blend composite (a medium is integrated along the ray; MIP, "
                     "MinIP, average and isosurface project one value)");
  if (s.brick)
    throw InputError("--classifier media with --distribute bricks is not supported (bricks composite one opacity "
                     "per pixel, a medium's transmittance is RGB)");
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
  validate_media(s, v);
  for (const auto& c : s.clips)
    if (c.axis < 0 || c.axis > 2 || !(c.min <= c.max)) throw InputError("--clip needs AXIS:MIN:MAX with MIN <= MAX");
}

}  // namespace vr
