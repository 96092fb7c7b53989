// The reference's emission colours for --classifier media (docs/media.md "Emission colours"),
// written independently of the device path's table (render/emission_table.*): its own Planck
// function (h, c and k_B in SI units), its own quadrature (the trapezoid rule over every 1 nm row
// of the CIE table, where the device sums every 5th row), the XYZ -> linear sRGB matrix as
// IEC 61966-2-1 prints it (the device derives its own from the primaries), its own sRGB decoding
// and colormap interpolation. Shared with the device path: the CIE 1931 table
// (scene/cie1931.h), the colormap presets' published values (scene/colormaps.h: data and lookup
// by name only) and the written specification (render/emission_table.h's header comment):
//   blackbody: XYZ of Planck's law at K against the CIE 1931 2-degree observer, Y = 1; linear
//   sRGB; negative components clamped to 0, then divided by the luminance
//   0.2126 r + 0.7152 g + 0.0722 b; K finite and positive.
//   a preset: its sRGB-encoded control points interpolated linearly, then decoded to linear RGB
//   (IEC 61966-2-1's curve). (The device table decodes at the control points and every 1/255
//   and interpolates in linear RGB, the transfer function's curve: within about 1e-4 of this.)
#pragma once
#include <glm/glm.hpp>

#include "scene/settings.h"

namespace vr::reference {

// A black body's XYZ at `kelvin`, scaled to Y = 1. Throws InputError unless finite and positive.
glm::dvec3 blackbody_xyz(double kelvin);

// Its linear sRGB colour after the gamut rule, luminance 1.
glm::vec3 blackbody_rgb(double kelvin);

// colour(t) for m.emission_map: t clamped to [0,1] (NaN -> 0); "blackbody" at
// K = K0 + t (K1 - K0), or the preset's linear colour at t. Throws InputError for another name,
// listing the accepted ones. Costs one spectral integral (471 exponentials) per blackbody call.
glm::vec3 emission_colour(const RenderSettings::Media& m, float t);

}  // namespace vr::reference
