// Procedural volumes, deterministic for a given size and seed. The analytic fields come with
// their exact gradients so the gradient stage can be tested against truth, not only against
// another implementation.
#pragma once
#include <cstdint>
#include <string>

#include <glm/glm.hpp>

#include "volume/volume.h"

namespace vr {

// An analytic density over the unit cube [0,1]^3 (normalized world units) and its gradient.
struct AnalyticField {
  virtual ~AnalyticField() = default;
  virtual float value(glm::dvec3 p) const = 0;
  virtual glm::dvec3 gradient(glm::dvec3 p) const = 0;
};

// f = 0.5 x + 0.3 y + 0.2 z: trilinear interpolation and central differences are exact on it.
struct LinearField final : AnalyticField {
  float value(glm::dvec3 p) const override;
  glm::dvec3 gradient(glm::dvec3 p) const override;
};

// A soft ball: 0.5 (1 - tanh((|p - c| - R) / w)), c = (0.5,0.5,0.5), R = 0.35, w = 0.08.
struct SphereField final : AnalyticField {
  float value(glm::dvec3 p) const override;
  glm::dvec3 gradient(glm::dvec3 p) const override;
};

// Marschner & Lobb (1994) test signal, f_M = 6, alpha = 0.25, mapped from [-1,1]^3 to [0,1]^3.
struct MarschnerLobbField final : AnalyticField {
  float value(glm::dvec3 p) const override;
  glm::dvec3 gradient(glm::dvec3 p) const override;
};

// Parsed "--procedural NAME[:N]".
struct ProceduralSpec {
  std::string name;  // linear | sphere | marschner-lobb | plume
  int size = 0;      // N; 0 = the default for the name
};
ProceduralSpec parse_procedural_spec(const std::string& text);  // throws InputError

// Samples an analytic field on an N^3 grid over the unit cube.
Volume sample_field(const AnalyticField& field, int n, const std::string& name);

// The default scene's smoke plume: a rising turbulent column from a small emitter at the bottom,
// widening and thinning as it rises. Dims N/2 x N x N/2, y up, densities in [0,1].
Volume make_plume(int n, uint32_t seed);

// Any procedural volume by spec (defaults: plume 128, others 64).
Volume make_procedural(const std::string& spec_text, uint32_t seed);

}  // namespace vr
