// The reference's participating medium (raymarch.h march_media; docs/media.md), written apart
// from kernels/march_media.cl: per sample a step of constant coefficients, integrated in double.
#include <algorithm>
#include <cmath>

#include "reference/blackbody.h"
#include "reference/raymarch.h"

namespace vr::reference {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double henyey_greenstein(double g, double cos_theta) {
  const double denom = 1.0 + g * g - 2.0 * g * cos_theta;
  return (1.0 - g * g) / (4.0 * kPi * std::pow(denom, 1.5));
}

namespace {

// The light's RGB transmittance at p through the medium: exp(-(absorb + scatter) x optical depth).
glm::dvec3 light_reaching(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 light) {
  double depth = 0.0;
  if (s.shadows == Shadows::rays) {
    depth = shadow_optical_depth(v, s, p, light);
  } else if (s.shadows == Shadows::volume) {
    depth = double(light_transmittance(v, s, p, light));  // the light grid holds the optical depth under media
  } else {
    return glm::dvec3(1.0);
  }
  const glm::dvec3 extinction = glm::dvec3(s.media.absorb) + glm::dvec3(s.media.scatter);
  return glm::exp(-extinction * depth);
}

// What one sample's step of length dt sends towards the eye, and its transmittance.
struct MediumStep {
  glm::dvec3 radiance{0.0}, transmittance{1.0};
  bool empty = true;
};

MediumStep medium_step(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 dir, glm::vec3 light) {
  const RenderSettings::Media& m = s.media;
  MediumStep step;
  const double rho = std::max(double(sample_density(v, s, p)), 0.0);
  glm::dvec3 emitted(0.0);
  if (!m.emission.empty()) {
    const float value = sample_channel(v, s, *v.volume.find_channel(m.emission), p);
    const double t = std::clamp((double(value) - m.emission_range.x) / (double(m.emission_range.y) - m.emission_range.x),
                                0.0, 1.0);
    if (t > 0.0) emitted = double(m.emission_scale) * t * glm::dvec3(emission_colour(m, float(t)));
  }
  if (!(rho > 0.0) && !(emitted.x > 0.0 || emitted.y > 0.0 || emitted.z > 0.0)) return step;
  step.empty = false;
  const glm::dvec3 tint = v.volume.color.empty() ? glm::dvec3(1.0) : glm::dvec3(sample_color(v, s, p));
  const glm::dvec3 sigma_t = rho * (glm::dvec3(m.absorb) + glm::dvec3(m.scatter));
  const glm::dvec3 sigma_s = rho * glm::dvec3(m.scatter) * tint;
  glm::dvec3 source = emitted;
  if (sigma_s.x > 0.0 || sigma_s.y > 0.0 || sigma_s.z > 0.0) {
    // Light travels along -L towards p, the scattered light along -dir towards the eye.
    const glm::vec3 L = towards_light(s, light, p, dir);
    const double phase = 4.0 * kPi * henyey_greenstein(m.phase_g, double(glm::dot(L, dir)));
    const glm::dvec3 in = glm::dvec3(s.light_color) * light_reaching(v, s, p, light) * phase + double(s.ambient);
    source += sigma_s * in;
  }
  for (int c = 0; c < 3; ++c) {
    const double x = sigma_t[c] * double(s.dt);
    step.transmittance[c] = std::exp(-x);
    // The exact integral of a constant source through the step: source (1 - e^-x) / sigma_t.
    step.radiance[c] = source[c] * (sigma_t[c] > 0.0 ? -std::expm1(-x) / sigma_t[c] : double(s.dt));
  }
  return step;
}

}  // namespace

MarchResult march_media(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray, glm::vec3 light) {
  MarchResult r;
  glm::dvec3 C(0.0), T(1.0);
  const bool forward = s.composite == Composite::forward;
  for (int i = 0; i < ray.count; ++i) {
    const int k = forward ? i : ray.count - 1 - i;
    const glm::vec3 p = ray.position(float(k));
    if (v.empty_cells && (*v.empty_cells)[macrocell_index(v.volume, p)]) continue;  // empty-space skipping
    if (v.counts) ++v.counts->primary;
    const MediumStep step = medium_step(v, s, p, ray.dir, light);
    if (step.empty) continue;
    if (forward) {
      const double A_before = 1.0 - (T.x + T.y + T.z) / 3.0;
      C += T * step.radiance;
      T *= step.transmittance;
      const double A = 1.0 - (T.x + T.y + T.z) / 3.0;
      if (A_before < s.depth_threshold && A >= s.depth_threshold) r.depth = ray.distance(p);
      if (std::max({T.x, T.y, T.z}) < 1.0 - double(s.early_termination)) break;
    } else {
      C = step.radiance + step.transmittance * C;
      T *= step.transmittance;
    }
  }
  r.rgba = {glm::vec3(C), float(1.0 - (T.x + T.y + T.z) / 3.0)};
  return r;
}

}  // namespace vr::reference
