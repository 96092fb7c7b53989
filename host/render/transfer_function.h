// The 1D transfer function of `--classifier tf`: colour and opacity over mapped density [0,1],
// built from a JSON file (`--tf`, our schema or ParaView's colour-map export) or from a preset
// (`--colormap` + `--opacity-points`), plus the baked lookup table the device samples and the
// interval opacity bound for empty-space skipping. Schema and rules: docs/transfer-functions.md.
#pragma once
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

#include "render/colormaps.h"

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

// --- The device lookup table.
//
// bake_lut returns `size` RGBA entries (straight colour, same layout as cl_float4), entry i =
// tf.evaluate(i / (size - 1.0)). Every consumer (kernel, scalar reference, lut_sample below)
// samples it with this rule, written here once:
//
//   x = density;  if (!(x >= 0)) x = 0;  if (x > 1) x = 1;   // clamp; NaN -> 0
//   t = x * (size - 1);
//   i = min((int)t, size - 2);                               // floor, since t >= 0
//   f = t - i;
//   return lut[i] + f * (lut[i + 1] - lut[i]);               // OpenCL mix(lut[i], lut[i+1], f)
//
// Entry i sits at density i/(size-1), not at the texel centre (i+0.5)/size that an OpenCL
// image with CLK_FILTER_LINEAR uses (which on typical GPUs also quantises f, often to 8 bits):
// a kernel that samples an image must use coordinate (t + 0.5)/size and accept that difference.
inline constexpr int kMinLutSize = 2, kMaxLutSize = 65536;
inline constexpr int kDefaultLutSize = 1024;

// Throws InputError if size is outside [kMinLutSize, kMaxLutSize].
std::vector<glm::vec4> bake_lut(const TransferFunction& tf, int size);

// The rule above, on the host (lut.size() >= 2).
glm::vec4 lut_sample(const std::vector<glm::vec4>& lut, float density) noexcept;

// --- Opacity bounds over a density interval, for empty-space skipping. lo and hi are clamped
// --- to [0,1] (NaN -> 0) and swapped if lo > hi.

// The exact maximum of tf.alpha over [lo, hi]: a piecewise-linear function peaks at an end of
// the interval or at a control point inside it. At a step it counts both sides (the supremum).
float max_alpha(const TransferFunction& tf, float lo, float hi) noexcept;

// The exact maximum of lut_sample(lut, x).a over x in [lo, hi], found in the rule's own scaled
// coordinate t = x * (size - 1), so float rounding of t cannot drop an entry (only the final
// interpolation may round, by an ulp, as it does in the kernel too). Use this one when the
// renderer samples the baked LUT: between entries the LUT can exceed max_alpha(tf, lo, hi)
// (an entry just outside [lo, hi] leaks in through the interpolation).
float lut_max_alpha(const std::vector<glm::vec4>& lut, float lo, float hi) noexcept;

}  // namespace vr
