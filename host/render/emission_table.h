// The device path's emission colour table for --classifier media (docs/media.md "Emission
// colours"): colour(t) over t in [0,1], baked into a table the kernel samples like the TF table
// (render/lut.h's rule). The reference computes the same colours itself
// (reference/blackbody.h); the two share only the CIE table (scene/cie1931.h), the colormap
// presets' data and the written specification.
//
// The specification, for the emission map "blackbody" at temperature K (kelvin):
//   1. XYZ = integral over 360..830 nm of B(lambda, K) * {x-bar, y-bar, z-bar}(lambda), with
//      B Planck's law (c2 = h c / k_B = 1.438776877e-2 m K, CODATA 2018) and the CIE 1931
//      2-degree observer; scaled to Y = 1.
//   2. Linear sRGB (IEC 61966-2-1: Rec.709 primaries, D65 white): rgb = M XYZ.
//   3. Gamut rule: a negative component (K below about 1900 K, where the Planckian locus leaves
//      the sRGB triangle beyond its red-green edge) is clamped to 0; then rgb is divided by its
//      luminance 0.2126 r + 0.7152 g + 0.0722 b, so every colour has luminance exactly 1 by
//      these weights.
// K must be finite and positive (however cool, the chromaticity tends to that of 830 nm,
// x = 0.7347, y = 0.2653). For a colormap preset's name, colour(t) is
// the preset's colour at t in linear RGB, decoded from its sRGB values as the transfer function
// decodes them (scene/transfer_function.h: transfer_function_from_colormap), not normalised.
//
// This side's quadrature (the reference uses another): the sum of the integrand at every 5 nm,
// 360, 365, ..., 830 nm (a Riemann sum with the CIE table's 5 nm rows, as CIE 015:2004 allows),
// in double precision; its M is derived from the primaries' and the white's chromaticities.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "scene/settings.h"

namespace vr {

// Step 1: a black body's XYZ at `kelvin`, scaled to Y = 1 (its chromaticity is x = X/(X+Y+Z),
// y = 1/(X+Y+Z)). Throws InputError for a temperature that is not finite and positive.
glm::dvec3 blackbody_xyz(double kelvin);

// Steps 1-3: the black body's linear sRGB colour at luminance 1.
glm::vec3 blackbody_rgb(double kelvin);

// "blackbody" and the colormap presets' names, joined by `separator` (for messages and help).
std::string emission_map_names(std::string_view separator);

// `size` entries, entry i = colour(t) at t = i/(size-1) as rgb with w = 0, for media.emission_map
// ("blackbody": K = K0 + t (K1 - K0), {K0, K1} = media.blackbody_kelvin; or a colormap preset).
// Throws InputError for an unknown map (naming the accepted ones), a size outside
// [kMinLutSize, kMaxLutSize] or, for blackbody, a temperature blackbody_xyz refuses.
std::vector<glm::vec4> make_emission_table(const RenderSettings::Media& media, int size);

}  // namespace vr
