// The reference's ray march (raymarch.h): a ray's samples, then the stage of its blend mode
// (march_composite with its pre-integrated segments, march_projection, march_isosurface), and
// the whole image. Written apart from kernels/march_*.cl, with the same names.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "kernels/shared_types.h"
#include "reference/raymarch.h"
#include "util/interrupt.h"

namespace vr::reference {

bool ray_samples(const SampledVolume& v, const RenderSettings& s, glm::vec3 o, glm::vec3 d, float jitter,
                 RaySamples& ray) {
  ray = RaySamples{o, d, 0.0f, 0.0f, jitter, s.dt, 0};
  glm::vec3 lo, hi;
  clipped(v, s, lo, hi);
  float t_near, t_far;
  if (!ray_box_intersect(o, d, lo, hi, t_near, t_far)) return false;
  ray.t_start = std::max(t_near, 0.0f);
  ray.t_end = t_far;
  const float span = (t_far - ray.t_start) / s.dt - jitter;
  ray.count = span >= 0.0f ? int(std::floor(span)) + 1 : 0;
  return true;
}

namespace {
void count_primary(const SampledVolume& v, unsigned long long n) {
  if (v.counts) v.counts->primary += n;
}
}  // namespace

MarchResult march_projection(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray) {
  MarchResult r;
  if (ray.count == 0) return r;
  double acc = s.blend == Blend::mip ? -INFINITY : s.blend == Blend::minip ? INFINITY : 0.0;
  bool nonempty = false;
  for (int k = 0; k < ray.count; ++k) {
    const glm::vec3 p = ray.position(float(k));
    const double rho = sample_density(v, s, p);
    // The depth: the first sample at the extremum, or of the average the first non-empty one.
    if ((s.blend == Blend::mip && rho > acc) || (s.blend == Blend::minip && rho < acc)) r.depth = ray.distance(p);
    if (s.blend == Blend::average && rho > 0.0 && !nonempty) {
      nonempty = true;
      r.depth = ray.distance(p);
    }
    acc = s.blend == Blend::mip ? std::max(acc, rho) : s.blend == Blend::minip ? std::min(acc, rho) : acc + rho;
  }
  count_primary(v, (unsigned long long)ray.count);
  if (s.blend == Blend::average) acc /= ray.count;
  const glm::vec4 c = classify_value(s, float(acc));
  r.rgba = {glm::vec3(c) * c.w, c.w};
  return r;
}

MarchResult march_isosurface(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray, glm::vec3 light) {
  MarchResult r;
  const glm::vec3 o = ray.origin, d = ray.dir;
  float prev_t = ray.t_start, prev_rho = 0.0f;
  for (int k = 0; k < ray.count; ++k) {
    const float t = ray.t_start + (float(k) + ray.jitter) * s.dt;
    const float rho = sample_density(v, s, o + t * d);
    count_primary(v, 1);
    if (rho < s.iso_value) {
      prev_t = t;
      prev_rho = rho;
      continue;
    }
    float t_hit = t;
    if (k > 0) {
      // Bisection keeps a bracket [lo, hi] with rho(lo) < iso <= rho(hi), then a secant step.
      float a = prev_t, b = t, ra = prev_rho, rb = rho;
      for (int i = 0; i < VR_ISO_REFINE_STEPS; ++i) {
        const float m = 0.5f * (a + b), rm = sample_density(v, s, o + m * d);
        if (rm >= s.iso_value) {
          b = m;
          rb = rm;
        } else {
          a = m;
          ra = rm;
        }
      }
      t_hit = rb > ra ? a + (b - a) * (s.iso_value - ra) / (rb - ra) : b;
    }
    const glm::vec3 p = o + t_hit * d;
    r.depth = ray.distance(p);
    const float T = light_transmittance(v, s, p, light);
    const glm::vec4 base = classify_value(s, s.iso_value);
    r.rgba = {shade_surface(s, p, d, light, glm::vec3(base), sample_gradient(v, s, p), T), 1.0f};
    return r;
  }
  return r;
}

namespace {
// One sample of a composite: false when it contributes nothing (zero density / zero TF opacity,
// or a macrocell that empty-space skipping leaps over), else its premultiplied colour and opacity.
bool composite_sample(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray, glm::vec3 light, int k,
                      glm::vec4& out) {
  const glm::vec3 p = ray.position(float(k));
  if (v.empty_cells && (*v.empty_cells)[macrocell_index(v.volume, p)]) return false;  // empty-space skipping
  count_primary(v, 1);
  const glm::vec4 gd = s.interp == Interp::nearest ? sample_nearest(v, p) : sample_trilinear_gradient(v, p);
  const float density = gd.w;
  if (s.classifier == Classifier::tf) {
    if (!(tf_alpha(*s.tf, density) > 0.0f)) return false;
    const glm::vec4 c = classify_tf(v, s, p, ray.dir, light, density, glm::vec3(gd));
    out = {glm::vec3(c) * c.w, c.w};
    return true;
  }
  if (!(density > 0.0f)) return false;  // no density: no colour, no opacity
  out = classify_report(v, s, p, ray.dir, light, density, glm::vec3(gd));
  return true;
}
}  // namespace

glm::vec4 classify_segment(const RenderSettings& s, float rho_front, float rho_back, float length) {
  // Sub-steps of at most 1/4096 of density (and at least 64), each a slab of the TF's own colour
  // and opacity at its middle density, in double.
  const double delta = double(rho_back) - double(rho_front);
  const int steps = 64 + int(std::ceil(std::fabs(delta) * 4096.0));
  const double h = double(length) / double(steps), unit = double(s.opacity_unit_distance);
  glm::dvec3 C(0.0);
  double T = 1.0;
  for (int i = 0; i < steps; ++i) {
    const float rho = float(double(rho_front) + delta * (double(i) + 0.5) / double(steps));
    const glm::vec4 c = tf_evaluate(*s.tf, rho);
    const double a = 1.0 - std::pow(1.0 - std::min(std::max(double(c.w), 0.0), 1.0), h / unit);
    C += T * a * glm::dvec3(glm::vec3(c));
    T *= 1.0 - a;
  }
  return {glm::vec3(C), float(1.0 - T)};
}

namespace {
// --preintegrate: the ray as segments between consecutive points of t_start, its samples and
// t_end, in compositing order, each classified by classify_segment and shaded at its midpoint.
MarchResult march_preintegrated(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray,
                                glm::vec3 light) {
  MarchResult r;
  if (ray.count == 0) return r;
  std::vector<float> t{ray.t_start};
  for (int k = 0; k < ray.count; ++k) t.push_back(ray.t_start + (float(k) + ray.jitter) * s.dt);
  t.push_back(ray.t_end);
  const bool forward = s.composite == Composite::forward;
  if (!forward) std::reverse(t.begin(), t.end());
  const glm::vec3 o = ray.origin, d = ray.dir;
  glm::vec3 C(0.0f);
  float A = 0.0f;
  float rho_a = sample_density(v, s, o + t[0] * d);
  for (size_t i = 1; i < t.size(); ++i) {
    const float rho_b = sample_density(v, s, o + t[i] * d), length = std::fabs(t[i] - t[i - 1]);
    if (i < t.size() - 1) count_primary(v, 1);  // the samples, as the kernel counts them
    const float front = forward ? rho_a : rho_b, back = forward ? rho_b : rho_a;
    rho_a = rho_b;
    if (!(length > 0.0f)) continue;
    glm::vec4 seg = classify_segment(s, front, back, length);
    if (!(seg.w > 0.0f)) continue;
    const glm::vec3 p = o + (0.5f * (t[i - 1] + t[i])) * d;
    const glm::vec3 g = sample_gradient(v, s, p);
    float a = seg.w;
    glm::vec3 rgb = glm::vec3(seg) / seg.w;
    if (s.gradient_opacity) {
      const float g_max = gradient_norm_scale(v, s);
      a *= g_max > 0.0f ? std::min(glm::length(g) / g_max, 1.0f) : 0.0f;
    }
    if (s.shading) rgb = shade_surface(s, p, d, light, rgb, g, light_transmittance(v, s, p, light));
    const glm::vec4 src(rgb * a, a);
    if (forward) {
      C += (1.0f - A) * glm::vec3(src);
      const bool below = A < s.depth_threshold;
      A += (1.0f - A) * src.w;
      if (below && A >= s.depth_threshold) r.depth = ray.distance(o + t[i] * d);
      if (A >= s.early_termination) break;
    } else {
      C = glm::vec3(src) + (1.0f - src.w) * C;
      A = src.w + (1.0f - src.w) * A;
    }
  }
  r.rgba = {C, A};
  return r;
}
}  // namespace

MarchResult march_composite(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray, glm::vec3 light) {
  if (s.preintegrate) return march_preintegrated(v, s, ray, light);
  MarchResult r;
  glm::vec3 C(0.0f);
  float A = 0.0f;
  glm::vec4 src;
  if (s.composite == Composite::forward) {
    // composite_front_to_back: C += (1-A) Csrc, A += (1-A) a
    for (int k = 0; k < ray.count; ++k) {
      if (!composite_sample(v, s, ray, light, k, src)) continue;
      C += (1.0f - A) * glm::vec3(src);
      const bool below = A < s.depth_threshold;
      A += (1.0f - A) * src.w;
      if (below && A >= s.depth_threshold) r.depth = ray.distance(ray.position(float(k)));
      if (A >= s.early_termination) break;
    }
  } else {
    // composite_back_to_front: C = Csrc + (1-a) C
    for (int k = ray.count - 1; k >= 0; --k) {
      if (!composite_sample(v, s, ray, light, k, src)) continue;
      C = glm::vec3(src) + (1.0f - src.w) * C;
      A = src.w + (1.0f - src.w) * A;
    }
  }
  r.rgba = {C, A};
  return r;
}

glm::vec4 march_ray(const SampledVolume& v, const RenderSettings& s, glm::vec3 o, glm::vec3 d, glm::vec3 light,
                    float jitter, float* depth) {
  RaySamples ray;
  MarchResult r;
  if (ray_samples(v, s, o, d, jitter, ray)) {
    switch (s.blend) {
      case Blend::mip:
      case Blend::minip:
      case Blend::average: r = march_projection(v, s, ray); break;
      case Blend::isosurface: r = march_isosurface(v, s, ray, light); break;
      case Blend::composite:
        r = s.classifier == Classifier::media ? march_media(v, s, ray, light) : march_composite(v, s, ray, light);
        break;
    }
  }
  if (depth) *depth = r.depth;
  return r.rgba;
}

Image render(const SampledVolume& sampled, const RenderSettings& s, const Camera& camera) {
  Image img(camera.width, camera.height);
  const glm::vec3 light = light_position(s, camera);
  SampledVolume v = sampled;
  std::vector<bool> empty;
  if (s.empty_space_skipping && s.blend == Blend::composite) {
    empty = empty_macrocells(v.volume, s);
    v.empty_cells = &empty;
  }
  Volume light_grid;
  if (s.shadows == Shadows::volume) {
    light_grid = light_volume(v, s, light);
    v.light_volume = &light_grid;
  }
  if (s.depth) img.depth.resize(img.pixels.size());
  for (int py = 0; py < camera.height; ++py) {
    throw_if_interrupted();  // a row at a time: Ctrl-C stops a long reference render too
    for (int px = 0; px < camera.width; ++px) {
      glm::vec3 o, d;
      primary_ray(camera, px, py, o, d);
      const float jitter = s.jitter ? jitter_offset(uint32_t(px), uint32_t(py), uint32_t(s.frame_index)) : 0.0f;
      float depth = 0;
      img.at(px, py) = march_ray(v, s, o, d, light, jitter, s.depth ? &depth : nullptr);
      if (s.depth) {
        img.depth[size_t(py) * size_t(camera.width) + size_t(px)] = depth;
      }
    }
  }
  return img;
}

}  // namespace vr::reference
