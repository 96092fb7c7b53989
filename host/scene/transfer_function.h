// The 1D transfer function of `--classifier tf`: colour and opacity over mapped density [0,1],
// built from a JSON file (`--tf`, our schema or ParaView's colour-map export) or from a preset
// (`--colormap` + `--opacity-points`), (the table the device samples from it: render/lut.h). Schema and rules: docs/transfer-functions.md.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

#include "scene/colormaps.h"

namespace vr {

// One control point each. Densities are mapped density units, like --iso.
struct ColorPoint {
  float density;
  glm::vec3 rgb;  // linear RGB in [0,1], the renderer's working space
};
struct OpacityPoint {
  float density;
  float alpha;  // in [0,1], per the renderer's reference step (its opacity correction rescales it)
};

// Two piecewise-linear curves, each through its control points in order; constant beyond the
// first and last point. Points are non-decreasing in density; two points at one density make a
// step, and at exactly that density the later point wins. The builders below guarantee at
// least one point in each list and every value in range; validate() checks a hand-made one.
struct TransferFunction {
  std::vector<ColorPoint> colors;
  std::vector<OpacityPoint> opacity;
  std::string description;  // what it was built from, for logs: "viridis, opacity 0:0,1:1"

  // (r, g, b, alpha), straight (not premultiplied) colour. density is clamped to [0,1] and NaN
  // is read as 0, like sample_colormap. An empty list evaluates as black / alpha 0.
  glm::vec4 evaluate(float density) const noexcept;
  float alpha(float density) const noexcept;
};

// --- Builders. Every malformed input throws vr::InputError (exit code 2) with one line that
// --- starts with the option or file name and says what is wrong.

// The default opacity ramp when --opacity-points is not given.
inline constexpr std::string_view kDefaultOpacityPoints = "0:0,1:1";

// Parses "D:A,D:A,...": at least one point, D and A finite numbers in [0,1], D non-decreasing.
// Spaces around numbers are allowed. `option` names the source in error messages.
std::vector<OpacityPoint> parse_opacity_points(std::string_view text,
                                               std::string_view option = "--opacity-points");

// A preset's colours (decoded from its sRGB values to linear RGB, see below) with an opacity ramp.
TransferFunction transfer_function_from_colormap(const Colormap& map, std::vector<OpacityPoint> opacity);

// --colormap NAME [--opacity-points D:A,...]: unknown names and bad point strings throw.
// Without opacity points the ramp is kDefaultOpacityPoints.
TransferFunction make_preset_transfer_function(std::string_view colormap_name,
                                               std::optional<std::string_view> opacity_points = std::nullopt);

// A TF from parsed JSON: our schema (an object with "colors" or "colormap") or a ParaView
// colour-map export (an array of objects, the first one used, or one such object with
// "RGBPoints"). `origin` (a file name) starts every error message. A scene file can pass its
// embedded object here.
TransferFunction transfer_function_from_json(const nlohmann::json& json, std::string_view origin);

// The same from JSON text; a syntax error names the line and column.
TransferFunction parse_transfer_function_json(std::string_view text, std::string_view origin);

// --tf FILE: reads and parses the file; the file name starts every error message.
TransferFunction load_transfer_function(const std::string& path);

// Throws InputError (prefixed by `origin`) unless both lists are non-empty, finite, in range and
// non-decreasing in density: the builders' guarantee, for a TF assembled by hand.
void validate(const TransferFunction& tf, std::string_view origin);

// sRGB-encoded display value -> linear (the IEC 61966-2-1 curve). Colours from presets, from
// ParaView files and, by default, from our schema are display values: they are interpolated as
// given (as matplotlib and ParaView do), resampled at every control point and every 1/255, and
// each sample is decoded with this, so the TF stays piecewise-linear in linear RGB and the
// colormap keeps its look after the image is encoded again.
float srgb_to_linear(float encoded) noexcept;

// Sizes of the device's TF lookup table (--lut-size; the table itself: render/lut.h).
inline constexpr int kMinLutSize = 2, kMaxLutSize = 65536;
inline constexpr int kDefaultLutSize = 1024;

}  // namespace vr
