// The device path's emission colour table (render/emission_table.h: the specification and this
// side's quadrature).
#include "render/emission_table.h"

#include <cmath>
#include <cstdio>
#include <optional>

#include "scene/cie1931.h"
#include "scene/colormaps.h"
#include "scene/transfer_function.h"
#include "util/error.h"

namespace vr {
namespace {

// The second radiation constant c2 = h c / k_B (CODATA 2018), in nanometre kelvin.
constexpr double kC2NanometreKelvin = 1.438776877e7;
constexpr int kStepNm = 5;  // the quadrature's step: every 5th row of the 1 nm table

// Planck's spectral radiance at `nm`, 2 h c^2 / (nm^5 (exp(c2 / (nm K)) - 1)), up to a factor
// common to every wavelength (which the Y = 1 scaling removes): divided by 2 h c^2 and
// multiplied by exp(c2 / (830 nm K)), so that no exponential overflows however cool the body,
// the longest wavelength's term stays near 1 and shorter ones underflow harmlessly to 0.
double planck_relative(double nm, double kelvin) {
  const double nm5 = nm * nm * nm * nm * nm;
  const double x = kC2NanometreKelvin / (nm * kelvin), x_longest = kC2NanometreKelvin / (cie1931::kLastNm * kelvin);
  return std::exp(x_longest - x) / (nm5 * -std::expm1(-x));
}

// XYZ -> linear sRGB, derived from IEC 61966-2-1's chromaticities: the primaries' XYZ (at
// Y = 1) as the columns of P, scaled by S = P^-1 W so that rgb = (1,1,1) is the white W (D65 at
// Y = 1); the result is (P diag(S))^-1. glm matrices are column-major: m[column][row].
glm::dmat3 xyz_to_linear_srgb() {
  auto xyz_of = [](double x, double y) { return glm::dvec3(x / y, 1.0, (1.0 - x - y) / y); };
  const glm::dmat3 primaries(xyz_of(0.64, 0.33), xyz_of(0.30, 0.60), xyz_of(0.15, 0.06));
  const glm::dvec3 white = xyz_of(0.3127, 0.3290);
  const glm::dvec3 s = glm::inverse(primaries) * white;
  const glm::dmat3 rgb_to_xyz(primaries[0] * s.x, primaries[1] * s.y, primaries[2] * s.z);
  return glm::inverse(rgb_to_xyz);
}

std::string kelvin_text(double kelvin) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", kelvin);
  return buffer;
}

}  // namespace

glm::dvec3 blackbody_xyz(double kelvin) {
  if (!std::isfinite(kelvin) || !(kelvin > 0.0))
    throw InputError("black-body temperature " + kelvin_text(kelvin) + " K: expected a finite positive temperature");
  glm::dvec3 xyz(0.0);
  for (int row = 0; row < cie1931::kSamples; row += kStepNm) {
    const double b = planck_relative(static_cast<double>(cie1931::kFirstNm + row), kelvin);
    const double* cmf = cie1931::kObserver[row];
    xyz += b * glm::dvec3(cmf[0], cmf[1], cmf[2]);
  }
  return xyz / xyz.y;
}

glm::vec3 blackbody_rgb(double kelvin) {
  static const glm::dmat3 to_rgb = xyz_to_linear_srgb();
  glm::dvec3 rgb = glm::max(to_rgb * blackbody_xyz(kelvin), glm::dvec3(0.0));  // the gamut rule's clamp
  const double luminance = 0.2126 * rgb.x + 0.7152 * rgb.y + 0.0722 * rgb.z;  // Rec.709 weights
  return glm::vec3(rgb / luminance);
}

std::string emission_map_names(std::string_view separator) {
  return "blackbody" + std::string(separator) + colormap_names_joined(separator);
}

std::vector<glm::vec4> make_emission_table(const RenderSettings::Media& media, int size) {
  if (size < kMinLutSize || size > kMaxLutSize)
    throw InputError("emission table size " + std::to_string(size) + " is outside [" + std::to_string(kMinLutSize) +
                     ", " + std::to_string(kMaxLutSize) + "]");
  const bool blackbody = media.emission_map == "blackbody";
  std::optional<TransferFunction> preset;
  if (!blackbody) {
    const auto map = find_colormap(media.emission_map);
    if (!map)
      throw InputError("unknown emission map " + shown(media.emission_map) + "; expected one of " + emission_map_names("|"));
    preset = transfer_function_from_colormap(*map, {});
  }
  const double k0 = media.blackbody_kelvin.x, k1 = media.blackbody_kelvin.y;
  std::vector<glm::vec4> table(static_cast<std::size_t>(size));
  for (int i = 0; i < size; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(size - 1);
    const glm::vec3 rgb =
        blackbody ? blackbody_rgb(k0 + t * (k1 - k0)) : glm::vec3(preset->evaluate(static_cast<float>(t)));
    table[std::size_t(i)] = glm::vec4(rgb, 0.0f);
  }
  return table;
}

}  // namespace vr
