// The device path's derived data (render/params.h).
#include "render/params.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "render/bricks.h"

namespace vr {

CameraBasis camera_basis(const Camera& c) {
  CameraBasis b;
  b.forward = glm::normalize(c.look_at - c.position);
  b.right = glm::normalize(glm::cross(b.forward, c.up));
  b.up = glm::cross(b.right, b.forward);
  return b;
}

gpu::CameraDesc make_camera_desc(const Camera& c) {
  const CameraBasis b = camera_basis(c);
  gpu::CameraDesc d{};
  d.position = {{c.position.x, c.position.y, c.position.z, 0.0f}};
  d.forward = {{b.forward.x, b.forward.y, b.forward.z, 0.0f}};
  d.right = {{b.right.x, b.right.y, b.right.z, 0.0f}};
  d.up = {{b.up.x, b.up.y, b.up.z, 0.0f}};
  d.tan_half_fov = std::tan(0.5f * glm::radians(c.fov_degrees));
  d.aspect = float(c.width) / float(c.height);
  d.width = c.width;
  d.height = c.height;
  return d;
}

void clip_box(const std::vector<ClipRange>& clips, glm::vec3& lo, glm::vec3& hi) {
  for (const auto& c : clips) {
    lo[c.axis] = std::max(lo[c.axis], c.min);
    hi[c.axis] = std::min(hi[c.axis], c.max);
  }
}

glm::ivec3 macrocell_dims(glm::ivec3 n) { return glm::max((n - 1 + kMacrocellSize - 1) / kMacrocellSize, glm::ivec3(1)); }

glm::ivec3 light_grid_dims(const RenderSettings& s, glm::ivec3 n) { return glm::min(n, glm::ivec3(s.light_volume_max_dim)); }

std::vector<std::pair<std::string, std::string>> mode_defines(const RenderSettings& s, const Camera& c,
                                                              GradientStorage gradients, DensityFetch fetch,
                                                              Storage storage) {
  auto num = [](int v) { return std::to_string(v); };
  return {{"VR_MODE_INTERP", num(mode_define(s.interp))},
          {"VR_MODE_COMPOSITE", num(mode_define(s.composite))},
          {"VR_MODE_SHADOWS", num(mode_define(s.shadows))},
          {"VR_MODE_CLASSIFIER", num(mode_define(s.classifier))},
          {"VR_MODE_BLEND", num(mode_define(s.blend))},
          {"VR_MODE_PROJECTION", num(mode_define(c.projection))},
          {"VR_MODE_JITTER", num(s.jitter ? 1 : 0)},
          {"VR_MODE_GRADIENTS", num(mode_define(gradients))},
          {"VR_MODE_DENSITY", num(mode_define(fetch))},
          {"VR_MODE_STORAGE", num(mode_define(storage))},
          {"VR_MODE_DEPTH", num(s.depth ? 1 : 0)},
          {"VR_MODE_PREINTEGRATE", num(s.preintegrate ? 1 : 0)},
          {"VR_MODE_BRICK", num(s.brick ? 1 : 0)},
          // The light at the eye of a perspective camera: shading takes L = -view direction.
          {"VR_LIGHT_AT_EYE", num(!s.light_direction && c.projection == Projection::perspective &&
                                          light_position(s, c) == c.position
                                      ? 1
                                      : 0)},
          {"VR_LIGHT_DIRECTIONAL", num(s.light_direction ? 1 : 0)},
          {"VR_MEDIA_EMISSION", num(s.classifier == Classifier::media && !s.media.emission.empty() ? 1 : 0)},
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
  // Clipping: the descriptor's box (a brick's: the whole volume's), cut by the planes.
  glm::vec3 lo(volume.box_min.s[0], volume.box_min.s[1], volume.box_min.s[2]);
  glm::vec3 hi(volume.box_max.s[0], volume.box_max.s[1], volume.box_max.s[2]);
  if (s.brick) {
    lo = s.brick->whole_min;
    hi = s.brick->whole_max;
    p.own_min = {{s.brick->own_min.x, s.brick->own_min.y, s.brick->own_min.z, 0.0f}};
    p.own_max = {{s.brick->own_max.x, s.brick->own_max.y, s.brick->own_max.z, 0.0f}};
    p.whole_origin = {{s.brick->whole_min.x, s.brick->whole_min.y, s.brick->whole_min.z, 0.0f}};
    p.brick_lo = {{float(s.brick->lo.x), float(s.brick->lo.y), float(s.brick->lo.z), 0.0f}};
  }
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
  if (s.light_direction) {
    const glm::vec3 dir = glm::normalize(*s.light_direction);
    p.light_direction = {{dir.x, dir.y, dir.z, 0.0f}};
  }
  const RenderSettings::Media& m = s.media;
  const glm::vec3 extinction = m.absorb + m.scatter;
  p.media_extinction = {{extinction.x, extinction.y, extinction.z, 0.0f}};
  p.media_scatter = {{m.scatter.x, m.scatter.y, m.scatter.z, 0.0f}};
  p.phase_g = m.phase_g;
  p.emission_scale = m.emission_scale;
  p.emission_lo = m.emission_range.x;
  p.emission_inv_width = 1.0f / (m.emission_range.y - m.emission_range.x);
  // The extinction a shadow ray's density sum is multiplied by; under media the least of the
  // channels, whose light lasts longest.
  const float shadow_extinction =
      s.classifier == Classifier::media ? std::min({extinction.x, extinction.y, extinction.z}) : s.kappa;
  p.shadow_sum_limit = shadow_extinction > 0.0f && s.shadow_dt > 0.0f
                           ? VR_SHADOW_DEPTH_CUTOFF / (s.shadow_dt * shadow_extinction)
                           : std::numeric_limits<float>::infinity();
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
  p.depth_threshold = s.depth_threshold;
  return p;
}

void set_brick_params(gpu::RenderParams& p, glm::ivec3 grid, const BrickLayout& layout) {
  if (layout.atlas_offset > size_t(0x7fffffff)) throw std::length_error("brick index too large for the kernels' offsets");
  p.brick_grid = {{grid.x, grid.y, grid.z, 0}};
  p.brick_layout = {{int(layout.constants_offset), int(layout.atlas_offset), layout.page_shift, 0}};
}

}  // namespace vr
