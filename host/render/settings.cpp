// Validation of render settings and the kernel parameter block.
#include "render/settings.h"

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
  for (const auto& c : s.clips)
    if (c.axis < 0 || c.axis > 2 || !(c.min <= c.max)) throw InputError("--clip needs AXIS:MIN:MAX with MIN <= MAX");
}

void clip_box(const std::vector<ClipRange>& clips, glm::vec3& lo, glm::vec3& hi) {
  for (const auto& c : clips) {
    lo[c.axis] = std::max(lo[c.axis], c.min);
    hi[c.axis] = std::min(hi[c.axis], c.max);
  }
}

float corrected_opacity(float alpha, float dt, float unit_distance) {
  return 1.0f - std::pow(1.0f - std::min(std::max(alpha, 0.0f), 1.0f), dt / unit_distance);
}

std::vector<glm::vec4> make_device_lut(const RenderSettings& s) {
  if (s.classifier == Classifier::report) {
    // The report's exp(-rho dt) over rho in [0,1], so the kernel calls no exp per sample.
    std::vector<glm::vec4> table(size_t(s.lut_size), glm::vec4(0.0f));
    for (int i = 0; i < s.lut_size; ++i)
      table[size_t(i)].x = float(std::exp(-double(i) / double(s.lut_size - 1) * double(s.dt)));
    return table;
  }
  std::vector<glm::vec4> lut = bake_lut(*s.tf, s.lut_size);
  if (s.blend == Blend::composite)
    for (auto& e : lut) e.w = corrected_opacity(e.w, s.dt, s.opacity_unit_distance);
  return lut;
}

float tf_zero_below(const std::vector<glm::vec4>& lut) {
  size_t zeros = 0;
  while (zeros < lut.size() && lut[zeros].w == 0.0f) ++zeros;
  if (zeros == lut.size()) return std::numeric_limits<float>::infinity();
  // Entries i and i+1 both zero for i <= zeros-2, i = (int)(x (size-1)): x < (zeros-1.5)/(size-1).
  if (zeros < 2) return -std::numeric_limits<float>::infinity();
  return float((double(zeros) - 1.5) / double(lut.size() - 1));
}

glm::ivec3 macrocell_dims(glm::ivec3 n) { return glm::max((n - 1 + kMacrocellSize - 1) / kMacrocellSize, glm::ivec3(1)); }

glm::ivec3 light_grid_dims(const RenderSettings& s, glm::ivec3 n) { return glm::min(n, glm::ivec3(s.light_volume_max_dim)); }

std::vector<std::pair<std::string, std::string>> mode_defines(const RenderSettings& s, const Camera& c,
                                                              GradientStorage gradients, DensityFetch fetch) {
  auto num = [](int v) { return std::to_string(v); };
  return {{"VR_MODE_INTERP", num(s.interp == Interp::trilinear ? VR_INTERP_TRILINEAR : VR_INTERP_NEAREST)},
          {"VR_MODE_COMPOSITE", num(s.composite == Composite::forward ? VR_COMPOSITE_FORWARD : VR_COMPOSITE_BACKWARD)},
          {"VR_MODE_SHADOWS", num(s.shadows == Shadows::rays     ? VR_SHADOWS_RAYS
                                  : s.shadows == Shadows::volume ? VR_SHADOWS_VOLUME
                                                                 : VR_SHADOWS_NONE)},
          {"VR_MODE_CLASSIFIER", num(s.classifier == Classifier::tf ? VR_CLASSIFIER_TF : VR_CLASSIFIER_REPORT)},
          {"VR_MODE_BLEND", num(int(s.blend))},
          {"VR_MODE_PROJECTION",
           num(c.projection == Projection::orthographic ? VR_PROJECTION_ORTHOGRAPHIC : VR_PROJECTION_PERSPECTIVE)},
          {"VR_MODE_JITTER", num(s.jitter ? 1 : 0)},
          {"VR_MODE_GRADIENTS",
           num(gradients == GradientStorage::on_the_fly ? VR_GRADIENTS_ON_THE_FLY : VR_GRADIENTS_STORED)},
          {"VR_MODE_DENSITY", num(fetch == DensityFetch::image ? VR_DENSITY_IMAGE : VR_DENSITY_BUFFER)},
          // The light at the eye of a perspective camera: shading takes L = -view direction.
          {"VR_LIGHT_AT_EYE",
           num(c.projection == Projection::perspective && light_position(s, c) == c.position ? 1 : 0)},
          {"VR_SHININESS", num(s.shininess)},
          {"VR_SPECULAR_POWER", num(s.specular_power)}};
}

glm::vec3 light_position(const RenderSettings& s, const Camera& c) {
  if (s.headlight) return c.position;
  return s.light_position ? *s.light_position : c.position + s.light_offset;
}

gpu::RenderParams make_render_params(const RenderSettings& s, const Camera& c, const gpu::VolumeDesc& volume) {
  gpu::RenderParams p{};
  p.volume = volume;
  if (s.gradient_max > 0.0f) p.volume.max_gradient_norm = s.gradient_max;
  // Clipping: the descriptor's box, cut by the planes.
  glm::vec3 lo(volume.box_min.s[0], volume.box_min.s[1], volume.box_min.s[2]);
  glm::vec3 hi(volume.box_max.s[0], volume.box_max.s[1], volume.box_max.s[2]);
  clip_box(s.clips, lo, hi);
  p.clip_min = {{lo.x, lo.y, lo.z, 0.0f}};
  p.clip_max = {{hi.x, hi.y, hi.z, 0.0f}};
  // The light grid spans the volume's box with light_grid_dims samples per axis.
  const glm::ivec3 n(volume.dims.s[0], volume.dims.s[1], volume.dims.s[2]);
  const glm::ivec3 ln = light_grid_dims(s, n);
  const glm::vec3 bmin(volume.box_min.s[0], volume.box_min.s[1], volume.box_min.s[2]);
  const glm::vec3 bmax(volume.box_max.s[0], volume.box_max.s[1], volume.box_max.s[2]);
  gpu::VolumeDesc& g = p.light_grid;
  g.dims = {{ln.x, ln.y, ln.z, 0}};
  g.origin = volume.box_min;
  g.box_min = volume.box_min;
  g.box_max = volume.box_max;
  for (int a = 0; a < 3; ++a) {
    g.spacing.s[a] = ln[a] > 1 ? (bmax[a] - bmin[a]) / float(ln[a] - 1) : 0.0f;
    g.inv_spacing.s[a] = ln[a] > 1 && g.spacing.s[a] > 0.0f ? 1.0f / g.spacing.s[a] : 0.0f;
  }
  p.camera = make_camera_desc(c);
  const glm::vec3 l = light_position(s, c);
  p.light_position = {{l.x, l.y, l.z, 0.0f}};
  p.light_color = {{s.light_color.x, s.light_color.y, s.light_color.z, 0.0f}};
  p.dt = s.dt;
  p.shadow_dt = s.shadow_dt;
  p.gain = s.gain;
  p.gradient_boost = s.gradient_boost;
  p.ambient = s.ambient;
  p.diffuse = s.diffuse;
  p.specular = s.specular;
  p.kappa = s.kappa;
  p.early_termination = s.early_termination;
  p.iso_value = s.iso_value;
  p.ortho_half_height = c.ortho_half_height;
  p.shading_flags = (s.shading ? VR_SHADE_LIGHTING : 0) | (s.two_sided ? VR_SHADE_TWO_SIDED : 0) |
                    (s.gradient_opacity ? VR_SHADE_GRADIENT_OPACITY : 0);
  p.tf_size = s.lut_size;
  // Skips no sample until the renderer sets it from the table (tf_zero_below).
  p.tf_zero_below = -std::numeric_limits<float>::infinity();
  p.frame_index = s.frame_index;
  return p;
}

}  // namespace vr
