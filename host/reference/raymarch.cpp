// The reference's sampling, shading and classification, one point at a time (the march along a ray
// is in march.cpp). Deliberately plain: explicit corner weights, per-sample exp, a per-point
// inside test for shadow rays, std::pow for the specular exponent.
#include "reference/raymarch.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "kernels/shared_types.h"
#include "util/interrupt.h"

namespace vr::reference {
namespace {

struct CornerWeights {
  glm::ivec3 lo, hi;  // corner indices per axis
  glm::vec3 w;        // weight of the hi corner per axis
};

CornerWeights corners(const Volume& vol, glm::vec3 p) {
  CornerWeights c;
  for (int a = 0; a < 3; ++a) {
    const int n = vol.dims[a];
    if (n == 1) {
      c.lo[a] = c.hi[a] = 0;
      c.w[a] = 0.0f;
      continue;
    }
    const float u = (p[a] - vol.origin[a]) / vol.spacing[a];
    const int i = std::min(std::max(int(std::floor(u)), 0), n - 2);
    c.lo[a] = i;
    c.hi[a] = i + 1;
    c.w[a] = std::min(std::max(u - float(i), 0.0f), 1.0f);
  }
  return c;
}

template <typename T, typename Fetch>
T trilinear(const CornerWeights& c, Fetch fetch) {
  const float x = c.w.x, y = c.w.y, z = c.w.z;
  const T c000 = fetch(c.lo.x, c.lo.y, c.lo.z), c100 = fetch(c.hi.x, c.lo.y, c.lo.z);
  const T c010 = fetch(c.lo.x, c.hi.y, c.lo.z), c110 = fetch(c.hi.x, c.hi.y, c.lo.z);
  const T c001 = fetch(c.lo.x, c.lo.y, c.hi.z), c101 = fetch(c.hi.x, c.lo.y, c.hi.z);
  const T c011 = fetch(c.lo.x, c.hi.y, c.hi.z), c111 = fetch(c.hi.x, c.hi.y, c.hi.z);
  // Along x, then y, then z (the standard formula; the report's printed one has typos).
  const T c00 = c000 * (1 - x) + c100 * x, c01 = c001 * (1 - x) + c101 * x;
  const T c10 = c010 * (1 - x) + c110 * x, c11 = c011 * (1 - x) + c111 * x;
  const T c0 = c00 * (1 - y) + c10 * y, c1 = c01 * (1 - y) + c11 * y;
  return c0 * (1 - z) + c1 * z;
}

bool inside(glm::vec3 lo, glm::vec3 hi, glm::vec3 q) {
  return q.x >= lo.x && q.y >= lo.y && q.z >= lo.z && q.x <= hi.x && q.y <= hi.y && q.z <= hi.z;
}

}  // namespace

// The volume's box cut by every --clip slab (docs/conventions.md "Cameras, clipping, jitter").
void clipped(const SampledVolume& v, const RenderSettings& s, glm::vec3& lo, glm::vec3& hi) {
  lo = v.volume.box_min();
  hi = v.volume.box_max();
  for (const ClipRange& c : s.clips) {
    if (c.min > lo[c.axis]) lo[c.axis] = c.min;
    if (c.max < hi[c.axis]) hi[c.axis] = c.max;
  }
}

namespace {

// Macrocells per axis: cells of VR_MACROCELL_SIZE voxel steps cover the n - 1 steps of an axis,
// at least one cell.
glm::ivec3 macrocell_count(glm::ivec3 dims) {
  glm::ivec3 cells;
  for (int a = 0; a < 3; ++a) {
    const int steps = dims[a] - 1;
    cells[a] = std::max(1, steps / VR_MACROCELL_SIZE + (steps % VR_MACROCELL_SIZE != 0 ? 1 : 0));
  }
  return cells;
}

}  // namespace

// The macrocell holding p, clamped into the grid.
size_t macrocell_index(const Volume& vol, glm::vec3 p) {
  const glm::ivec3 cells = macrocell_count(vol.dims);
  glm::ivec3 c;
  for (int a = 0; a < 3; ++a) {
    const float u = vol.dims[a] > 1 ? (p[a] - vol.origin[a]) / vol.spacing[a] : 0.0f;
    c[a] = std::min(std::max(int(std::floor(u / float(VR_MACROCELL_SIZE))), 0), cells[a] - 1);
  }
  return size_t(c.x) + size_t(cells.x) * (size_t(c.y) + size_t(cells.y) * size_t(c.z));
}

namespace {

// One piecewise-linear TF curve at x in [0,1] (docs/transfer-functions.md): constant before the
// first and after the last point; between points, the lerp of the last point at or left of x and
// the next one, so at a step (two points at one density) the later point wins.
template <typename Point, typename Value>
Value tf_curve(const std::vector<Point>& points, float x, Value Point::*value) {
  if (points.empty()) return Value(0.0f);
  if (x < points.front().density) return points.front().*value;
  size_t i = 0;
  while (i + 1 < points.size() && points[i + 1].density <= x) ++i;
  if (i + 1 == points.size()) return points.back().*value;
  const Point& a = points[i];
  const Point& b = points[i + 1];
  const float t = (x - a.density) / (b.density - a.density);
  return a.*value + t * (b.*value - a.*value);
}

float unit_density(float density) { return density >= 0.0f ? std::min(density, 1.0f) : 0.0f; }  // NaN -> 0

}  // namespace

float tf_alpha(const TransferFunction& tf, float density) {
  return tf_curve(tf.opacity, unit_density(density), &OpacityPoint::alpha);
}

namespace {

float trilinear_scalar(const Volume& grid, glm::vec3 p) {
  return trilinear<float>(corners(grid, p), [&](int i, int j, int k) { return grid.at(i, j, k); });
}

}  // namespace

float sample_density(const SampledVolume& v, const RenderSettings& s, glm::vec3 p) {
  return s.interp == Interp::nearest ? sample_nearest(v, p).w : sample_trilinear(v, p);
}

namespace {
// The voxel nearest p (rounding half up), clamped into the grid.
size_t nearest_index(const Volume& vol, glm::vec3 p) {
  glm::ivec3 idx;
  for (int a = 0; a < 3; ++a) {
    const int n = vol.dims[a];
    const float u = n > 1 ? (p[a] - vol.origin[a]) / vol.spacing[a] : 0.0f;
    idx[a] = std::min(std::max(int(std::floor(u + 0.5f)), 0), n - 1);
  }
  return vol.index(idx.x, idx.y, idx.z);
}
}  // namespace

float sample_channel(const SampledVolume& v, const RenderSettings& s, const Channel& channel, glm::vec3 p) {
  if (s.interp == Interp::nearest) return channel.values[nearest_index(v.volume, p)];
  return trilinear<float>(corners(v.volume, p),
                          [&](int i, int j, int k) { return channel.values[v.volume.index(i, j, k)]; });
}

glm::vec3 sample_color(const SampledVolume& v, const RenderSettings& s, glm::vec3 p) {
  if (s.interp == Interp::nearest) return v.volume.color[nearest_index(v.volume, p)];
  return trilinear<glm::vec3>(corners(v.volume, p),
                              [&](int i, int j, int k) { return v.volume.color[v.volume.index(i, j, k)]; });
}

glm::vec3 sample_gradient(const SampledVolume& v, const RenderSettings& s, glm::vec3 p) {
  return glm::vec3(s.interp == Interp::nearest ? sample_nearest(v, p) : sample_trilinear_gradient(v, p));
}

namespace {

// Exact TF value from its control points (no lookup table), with the step's opacity correction
// when compositing.
glm::vec4 tf_value(const RenderSettings& s, float density) {
  glm::vec4 c = tf_evaluate(*s.tf, density);
  if (s.blend == Blend::composite) c.w = 1.0f - std::pow(1.0f - c.w, s.dt / s.opacity_unit_distance);
  return c;
}

}  // namespace

glm::vec4 classify_value(const RenderSettings& s, float v) {
  return s.classifier == Classifier::tf ? tf_value(s, v) : glm::vec4(jet_colormap(v), 1.0f);
}


glm::vec4 tf_evaluate(const TransferFunction& tf, float density) {
  const float x = unit_density(density);
  return {tf_curve(tf.colors, x, &ColorPoint::rgb), tf_curve(tf.opacity, x, &OpacityPoint::alpha)};
}

float max_alpha(const TransferFunction& tf, float lo, float hi) {
  lo = unit_density(lo);
  hi = unit_density(hi);
  if (lo > hi) std::swap(lo, hi);
  // A piecewise-linear curve peaks at an end or at a control point; a point in (lo, hi] counts
  // with its own alpha, which at a step also takes in the step's left side.
  float peak = std::max(tf_alpha(tf, lo), tf_alpha(tf, hi));
  for (const OpacityPoint& q : tf.opacity)
    if (q.density > lo && q.density <= hi) peak = std::max(peak, q.alpha);
  return peak;
}

glm::vec3 light_position(const RenderSettings& s, const Camera& camera) {
  if (s.headlight) return camera.position;
  if (s.light_position) return *s.light_position;
  return camera.position + s.light_offset;
}

bool ray_box_intersect(glm::vec3 o, glm::vec3 d, glm::vec3 box_min, glm::vec3 box_max, float& t_near, float& t_far) {
  t_near = -INFINITY;
  t_far = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (!(box_min[a] <= box_max[a])) return false;  // an empty (clipped-away) box: never swapped
    if (d[a] == 0.0f) {
      // Parallel to this slab: inside it for every t, or never.
      if (o[a] < box_min[a] || o[a] > box_max[a]) return false;
      continue;
    }
    float t0 = (box_min[a] - o[a]) / d[a], t1 = (box_max[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
  }
  return t_far >= std::max(t_near, 0.0f);
}

float sample_trilinear(const SampledVolume& v, glm::vec3 p) { return trilinear_scalar(v.volume, p); }

std::vector<bool> empty_macrocells(const Volume& vol, const RenderSettings& s) {
  const glm::ivec3 cells = macrocell_count(vol.dims);
  std::vector<bool> empty(size_t(cells.x) * size_t(cells.y) * size_t(cells.z));
  const int B = VR_MACROCELL_SIZE;
  const Channel* emission =
      s.classifier == Classifier::media && !s.media.emission.empty() ? vol.find_channel(s.media.emission) : nullptr;
  for (int cz = 0; cz < cells.z; ++cz)
    for (int cy = 0; cy < cells.y; ++cy)
      for (int cx = 0; cx < cells.x; ++cx) {
        float lo = INFINITY, hi = -INFINITY;
        for (int k = std::max(cz * B - 1, 0); k <= std::min((cz + 1) * B + 1, vol.dims.z - 1); ++k)
          for (int j = std::max(cy * B - 1, 0); j <= std::min((cy + 1) * B + 1, vol.dims.y - 1); ++j)
            for (int i = std::max(cx * B - 1, 0); i <= std::min((cx + 1) * B + 1, vol.dims.x - 1); ++i) {
              lo = std::min(lo, vol.at(i, j, k));
              hi = std::max(hi, vol.at(i, j, k));
            }
        bool contributes = s.classifier == Classifier::tf ? max_alpha(*s.tf, lo, hi) > 0.0f : hi > 0.0f;
        if (emission) {
          // Media: a cell whose channel exceeds the emission range's low end emits.
          for (int k = std::max(cz * B - 1, 0); k <= std::min((cz + 1) * B + 1, vol.dims.z - 1); ++k)
            for (int j = std::max(cy * B - 1, 0); j <= std::min((cy + 1) * B + 1, vol.dims.y - 1); ++j)
              for (int i = std::max(cx * B - 1, 0); i <= std::min((cx + 1) * B + 1, vol.dims.x - 1); ++i)
                if (emission->values[vol.index(i, j, k)] > s.media.emission_range.x) contributes = true;
        }
        empty[size_t(cx) + size_t(cells.x) * (size_t(cy) + size_t(cells.y) * size_t(cz))] = !contributes;
      }
  return empty;
}

Volume light_volume(const SampledVolume& sampled, const RenderSettings& s, glm::vec3 light) {
  SampledVolume v = sampled;
  v.counts = nullptr;  // building the grid is not part of the frame's samples
  Volume grid;
  // The volume's dims, each capped at --light-volume-size.
  for (int a = 0; a < 3; ++a) grid.dims[a] = std::min(v.volume.dims[a], s.light_volume_max_dim);
  grid.origin = v.volume.box_min();
  for (int a = 0; a < 3; ++a) grid.spacing[a] = grid.dims[a] > 1 ? v.volume.box_size()[a] / float(grid.dims[a] - 1) : 0.0f;
  grid.density.resize(grid.voxel_count());
  for (int k = 0; k < grid.dims.z; ++k)
    for (int j = 0; j < grid.dims.y; ++j)
      for (int i = 0; i < grid.dims.x; ++i)
        grid.density[grid.index(i, j, k)] =
            s.classifier == Classifier::media ? float(shadow_optical_depth(v, s, grid.position(i, j, k), light))
                                              : shadow_transmittance(v, s, grid.position(i, j, k), light);
  return grid;
}

glm::vec4 sample_trilinear_gradient(const SampledVolume& v, glm::vec3 p) {
  return trilinear<glm::vec4>(corners(v.volume, p),
                              [&](int i, int j, int k) { return v.gradient_density[v.volume.index(i, j, k)]; });
}

glm::vec4 sample_nearest(const SampledVolume& v, glm::vec3 p) {
  return v.gradient_density[nearest_index(v.volume, p)];
}

glm::vec3 jet_colormap(float x) {
  x = std::min(std::max(x, 0.0f), 1.0f);
  auto ramp = [](float t) {  // 0 below 1/8 .. rises to 1 at 3/8 .. 1 until 5/8 .. falls to 0 at 7/8
    if (t < 0.125f) return 0.0f;
    if (t < 0.375f) return 4.0f * t - 0.5f;
    if (t < 0.625f) return 1.0f;
    if (t < 0.875f) return 3.5f - 4.0f * t;
    return 0.0f;
  };
  const float r = x < 0.875f ? ramp(x - 0.25f) : 4.5f - 4.0f * x;
  const float g = ramp(x);
  const float b = x < 0.125f ? 0.5f + 4.0f * x : ramp(x + 0.25f);
  return {r, g, b};
}

namespace {
// The direction of a shadow ray from p and how far it may go: towards the point light and up to
// it, or along --light-dir without end; false for a sample at the point light itself.
bool shadow_ray(const RenderSettings& s, glm::vec3 p, glm::vec3 light, glm::vec3& L, float& dist) {
  if (s.light_direction) {
    L = glm::normalize(*s.light_direction);
    dist = INFINITY;
    return true;
  }
  dist = glm::length(light - p);
  if (!(dist > 0.0f)) return false;
  L = (light - p) / dist;
  return true;
}
}  // namespace

float shadow_transmittance(const SampledVolume& v, const RenderSettings& s, glm::vec3 sample, glm::vec3 light) {
  glm::vec3 L, lo, hi;
  float dist;
  clipped(v, s, lo, hi);
  const glm::vec3 p = glm::clamp(sample, lo, hi);  // a sample on a face may lie a rounding error outside
  if (!shadow_ray(s, p, light, L, dist)) return 1.0f;
  // The ray stops once the light left is below exp(-VR_SHADOW_DEPTH_CUTOFF) (the specification's
  // cutoff, shared_types.h).
  const float T_cutoff = std::exp(-VR_SHADOW_DEPTH_CUTOFF);
  float T = 1.0f;
  for (int j = 1; !(T < T_cutoff); ++j) {
    const float t = float(j) * s.shadow_dt;
    if (t > dist) break;  // the light is reached
    const glm::vec3 q = p + t * L;
    if (!inside(lo, hi, q)) break;
    T *= std::exp(-s.kappa * sample_trilinear(v, q) * s.shadow_dt);
    if (v.counts) ++v.counts->shadow;
  }
  return T;
}

double shadow_optical_depth(const SampledVolume& v, const RenderSettings& s, glm::vec3 sample, glm::vec3 light) {
  glm::vec3 L, lo, hi;
  float dist;
  clipped(v, s, lo, hi);
  const glm::vec3 p = glm::clamp(sample, lo, hi);
  if (!shadow_ray(s, p, light, L, dist)) return 0.0;
  // Until the least attenuated channel's optical depth passes the cutoff (shared_types.h).
  const glm::vec3 extinction = s.media.absorb + s.media.scatter;
  const double least = std::min({extinction.x, extinction.y, extinction.z});
  double depth = 0.0;
  for (int j = 1; !(depth * least > double(VR_SHADOW_DEPTH_CUTOFF)); ++j) {
    const float t = float(j) * s.shadow_dt;
    const glm::vec3 q = p + t * L;
    if (t > dist || !inside(lo, hi, q)) break;
    depth += double(sample_trilinear(v, q)) * double(s.shadow_dt);
    if (v.counts) ++v.counts->shadow;
  }
  return depth;
}

float light_transmittance(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 light) {
  if (s.shadows == Shadows::rays) return shadow_transmittance(v, s, p, light);
  if (s.shadows == Shadows::volume) {
    if (v.counts) ++v.counts->shadow;
    return trilinear_scalar(*v.light_volume, p);
  }
  return 1.0f;
}

glm::vec3 towards_light(const RenderSettings& s, glm::vec3 light, glm::vec3 p, glm::vec3 view_dir) {
  if (s.light_direction) return glm::normalize(*s.light_direction);
  const glm::vec3 v = light - p;
  const float length = glm::length(v);
  return length > 0.0f ? v / length : -view_dir;
}


// What gradient norms are divided by: --gradient-max when given, else the volume's largest.
float gradient_norm_scale(const SampledVolume& v, const RenderSettings& s) {
  return s.gradient_max > 0.0f ? s.gradient_max : v.max_gradient_norm;
}


glm::vec4 classify_report(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 view_dir,
                          glm::vec3 light, float density, glm::vec3 gradient) {
  const float gn = glm::length(gradient), g_max = gradient_norm_scale(v, s);
  const float enhancement = g_max > 0.0f ? 1.0f + s.gradient_boost * gn / g_max : 1.0f;
  const glm::vec3 material = jet_colormap(density);
  glm::vec3 phong = s.ambient * material;  // ambient light on the material's colour
  if (gn > VR_MIN_GRADIENT_NORM) {
    const glm::vec3 N = gradient / gn, L = towards_light(s, light, p, view_dir), V = -view_dir;
    const float ndl = glm::dot(N, L);
    const glm::vec3 R = 2.0f * ndl * N - L;
    const float T = light_transmittance(v, s, p, light);
    const glm::vec3 diffuse = std::max(ndl, 0.0f) * material;
    // A surface lit from behind (N.L <= 0) has no highlight.
    const glm::vec3 specular(ndl > 0.0f ? std::pow(std::max(glm::dot(R, V), 0.0f), float(s.shininess)) : 0.0f);
    phong += T * s.light_color * (diffuse + specular);
  }
  const glm::vec3 colour = s.gain * phong * s.dt * density * enhancement;
  const float transparency = std::exp(-density * s.dt) * enhancement;
  const float opacity = std::min(std::max(1.0f - transparency, 0.0f), 1.0f);
  return {colour, opacity};
}

float jitter_offset(uint32_t px, uint32_t py, uint32_t frame) {
  uint32_t h = (px * 0x8da6b343u) ^ (py * 0xd8163841u) ^ (frame * 0xcb1ab31fu);
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return float(h >> 8) / 16777216.0f;
}

void primary_ray(const Camera& camera, int px, int py, glm::vec3& o, glm::vec3& d) {
  // docs/conventions.md "Camera": f = normalize(C - P), r = normalize(f x U), u = r x f.
  const glm::vec3 forward = glm::normalize(camera.look_at - camera.position);
  const glm::vec3 right = glm::normalize(glm::cross(forward, camera.up));
  const glm::vec3 up = glm::cross(right, forward);
  const float aspect = float(camera.width) / float(camera.height);
  const float x = (2.0f * (float(px) + 0.5f) / float(camera.width) - 1.0f) * aspect;
  const float y = 1.0f - 2.0f * (float(py) + 0.5f) / float(camera.height);
  if (camera.projection == Projection::orthographic) {
    o = camera.position + camera.ortho_half_height * x * right + camera.ortho_half_height * y * up;
    d = forward;
  } else {
    const float tan_half = std::tan(glm::radians(camera.fov_degrees) * 0.5f);
    o = camera.position;
    d = glm::normalize(forward + x * tan_half * right + y * tan_half * up);
  }
}

glm::vec3 shade_surface(const RenderSettings& s, glm::vec3 p, glm::vec3 view_dir, glm::vec3 light, glm::vec3 base,
                        glm::vec3 gradient, float T) {
  if (!s.shading) return base;
  glm::vec3 colour = s.ambient * base;
  const float gn = glm::length(gradient);
  if (!(gn > VR_MIN_GRADIENT_NORM)) return colour;
  const glm::vec3 V = -view_dir;
  glm::vec3 N = -gradient / gn;  // VTK: the normal is the negative gradient
  if (s.two_sided && glm::dot(N, V) < 0.0f) N = -N;
  const glm::vec3 L = towards_light(s, light, p, view_dir);
  const float ndl = glm::dot(N, L);
  if (ndl <= 0.0f) return colour;  // facing away from the light: no diffuse, no specular
  const glm::vec3 R = 2.0f * ndl * N - L;
  const float spec = s.specular * std::pow(std::max(glm::dot(R, V), 0.0f), float(s.specular_power));
  return colour + T * s.light_color * (s.diffuse * ndl * base + glm::vec3(spec));
}

glm::vec4 classify_tf(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 view_dir, glm::vec3 light,
                      float density, glm::vec3 gradient) {
  glm::vec4 c = tf_value(s, density);
  if (s.gradient_opacity) {
    const float g_max = gradient_norm_scale(v, s);
    c.w *= g_max > 0.0f ? std::min(glm::length(gradient) / g_max, 1.0f) : 0.0f;
  }
  if (s.shading) {
    const float T = light_transmittance(v, s, p, light);
    c = glm::vec4(shade_surface(s, p, view_dir, light, glm::vec3(c), gradient, T), c.w);
  }
  return c;
}

}  // namespace vr::reference
