// The reference's emission colours (reference/blackbody.h), one colour per call, no tables.
#include "reference/blackbody.h"

#include <cmath>
#include <string>

#include "scene/cie1931.h"
#include "scene/colormaps.h"
#include "util/error.h"

namespace vr::reference {
namespace {

// CODATA 2018 exact SI values.
constexpr double kPlanck = 6.62607015e-34;      // h, J s
constexpr double kLightSpeed = 299792458.0;     // c, m / s
constexpr double kBoltzmann = 1.380649e-23;     // k_B, J / K

// Planck's law, the spectral radiance of a black body at a wavelength in metres,
// 2 h c^2 / lambda^5 / (exp(u) - 1) with u = h c / (lambda k_B T), in W sr^-1 m^-3 times
// exp(-u_ref): that factor, the same at every wavelength, cancels in the Y = 1 scaling and keeps
// the exponential from overflowing for a cool body when u_ref is the smallest u (the longest
// wavelength's): then exp(u_ref - u) <= 1. exp(u) - 1 = exp(u) (1 - exp(-u)).
double planck_scaled(double metres, double kelvin, double u_ref) {
  const double l2 = metres * metres;
  const double a = 2.0 * kPlanck * kLightSpeed * kLightSpeed / (l2 * l2 * metres);
  const double u = kPlanck * kLightSpeed / (metres * kBoltzmann * kelvin);
  const double one_minus = u > 40.0 ? 1.0 : 1.0 - std::exp(-u);  // exp(-40) is below double's epsilon
  return a * std::exp(u_ref - u) / one_minus;
}

// IEC 61966-2-1:1999's XYZ (D65, Y = 1) to linear sRGB matrix, row by row as the standard prints it.
constexpr double kXyzToSrgb[3][3] = {
    {3.2406, -1.5372, -0.4986},
    {-0.9689, 1.8758, 0.0415},
    {0.0557, -0.2040, 1.0570},
};

// IEC 61966-2-1's decoding of one sRGB-encoded component.
double srgb_decode(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// A preset's display colour at x in [0,1]: the lerp between the control points around x.
glm::dvec3 preset_display(const Colormap& map, double x) {
  auto at = [&](std::size_t i) {
    const double p = map.x ? double(map.x[i]) : double(i) / double(map.size - 1);
    return p;
  };
  auto rgb = [&](std::size_t i) { return glm::dvec3(map.rgb[i][0], map.rgb[i][1], map.rgb[i][2]); };
  if (x <= at(0)) return rgb(0);
  for (std::size_t i = 1; i < map.size; ++i) {
    if (x <= at(i)) {
      const double f = (x - at(i - 1)) / (at(i) - at(i - 1));
      return rgb(i - 1) * (1.0 - f) + rgb(i) * f;
    }
  }
  return rgb(map.size - 1);
}

}  // namespace

glm::dvec3 blackbody_xyz(double kelvin) {
  if (!(kelvin > 0.0) || !std::isfinite(kelvin))
    throw InputError("black-body temperature " + std::to_string(kelvin) + " K: not a finite positive temperature");
  const double u_ref = kPlanck * kLightSpeed / (cie1931::kLastNm * 1e-9 * kBoltzmann * kelvin);
  // Trapezoid rule over the table's 1 nm rows (weight 1/2 at both ends; the step cancels).
  double X = 0.0, Y = 0.0, Z = 0.0;
  for (int nm = cie1931::kFirstNm; nm <= cie1931::kLastNm; ++nm) {
    const double w = (nm == cie1931::kFirstNm || nm == cie1931::kLastNm) ? 0.5 : 1.0;
    const double* bar = cie1931::kObserver[nm - cie1931::kFirstNm];
    const double e = w * planck_scaled(nm * 1e-9, kelvin, u_ref);
    X += e * bar[0];
    Y += e * bar[1];
    Z += e * bar[2];
  }
  return {X / Y, 1.0, Z / Y};
}

glm::vec3 blackbody_rgb(double kelvin) {
  const glm::dvec3 xyz = blackbody_xyz(kelvin);
  double c[3];
  for (int row = 0; row < 3; ++row) {
    c[row] = kXyzToSrgb[row][0] * xyz.x + kXyzToSrgb[row][1] * xyz.y + kXyzToSrgb[row][2] * xyz.z;
    if (c[row] < 0.0) c[row] = 0.0;  // outside the sRGB gamut
  }
  const double y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
  return {float(c[0] / y), float(c[1] / y), float(c[2] / y)};
}

glm::vec3 emission_colour(const RenderSettings::Media& m, float t) {
  const double u = t > 0.0f ? (t < 1.0f ? double(t) : 1.0) : 0.0;  // NaN -> 0
  if (m.emission_map == "blackbody") {
    const double k0 = m.blackbody_kelvin.x, k1 = m.blackbody_kelvin.y;
    return blackbody_rgb(k0 + u * (k1 - k0));
  }
  const auto map = find_colormap(m.emission_map);
  if (!map) {
    std::string names = "blackbody";
    for (const auto name : kColormapNames) names += ", " + std::string(name);
    std::string name;  // one line whatever the setting holds
    for (const char ch : m.emission_map.substr(0, 60)) name += static_cast<unsigned char>(ch) < 0x20 ? '?' : ch;
    throw InputError("emission map '" + name + "' is not one of " + names);
  }
  const glm::dvec3 display = preset_display(*map, u);
  return {float(srgb_decode(display.x)), float(srgb_decode(display.y)), float(srgb_decode(display.z))};
}

}  // namespace vr::reference
