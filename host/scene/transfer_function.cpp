// Transfer-function evaluation, the builders (JSON schemas, presets, opacity-point strings)
// with their input validation, LUT baking and the opacity bounds. Every user-facing failure is
// a one-line vr::InputError that names the file or option first.
#include "scene/transfer_function.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "util/error.h"

namespace vr {
namespace {

using nlohmann::json;

[[noreturn]] void fail(std::string_view origin, const std::string& message) {
  throw InputError(std::string(origin) + ": " + message);
}

std::string number_text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

constexpr float clamp_unit(float x) noexcept {
  if (!(x >= 0.0f)) return 0.0f;  // also NaN
  return x > 1.0f ? 1.0f : x;
}

// Both curves: the first point strictly right of x and its predecessor, lerp between them;
// constant outside. At a step (equal densities) upper_bound lands after the later point.
template <class Point, class Value>
Value interpolate(const std::vector<Point>& points, float x, Value Point::*value) noexcept {
  const auto right = std::upper_bound(points.begin(), points.end(), x,
                                      [](float d, const Point& p) { return d < p.density; });
  if (right == points.begin()) return points.front().*value;
  if (right == points.end()) return points.back().*value;
  const Point& p0 = *(right - 1);
  const Point& p1 = *right;
  const float t = (x - p0.density) / (p1.density - p0.density);  // p0.density <= x < p1.density
  return p0.*value + (p1.*value - p0.*value) * t;
}

glm::vec3 decode(const glm::vec3& display) noexcept {
  return {srgb_to_linear(display.x), srgb_to_linear(display.y), srgb_to_linear(display.z)};
}

// Display-space control points -> linear ones. Interpolating display values (what matplotlib
// and ParaView do) and decoding afterwards is not linear in linear RGB, so the curve is
// resampled at every 1/255 between the points; a 256-entry table gains no points.
std::vector<ColorPoint> decode_display_colors(const std::vector<ColorPoint>& display) {
  constexpr int kSteps = 255;
  std::vector<ColorPoint> linear;
  for (std::size_t i = 0; i < display.size(); ++i) {
    const ColorPoint& a = display[i];
    linear.push_back({a.density, decode(a.rgb)});
    if (i + 1 == display.size()) break;
    const ColorPoint& b = display[i + 1];
    for (int k = static_cast<int>(a.density * kSteps); k <= kSteps; ++k) {
      const float grid = static_cast<float>(k) / static_cast<float>(kSteps);
      if (grid <= a.density) continue;
      if (grid >= b.density) break;
      const float t = (grid - a.density) / (b.density - a.density);
      linear.push_back({grid, decode(a.rgb + (b.rgb - a.rgb) * t)});
    }
  }
  return linear;
}

// ---- JSON reading: each helper names the JSON path ("colors[2][0]") of what it rejects.

double finite_number(const json& j, std::string_view origin, const std::string& path) {
  if (!j.is_number()) fail(origin, path + ": expected a number, got " + j.type_name());
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(origin, path + ": " + number_text(v) + " is not finite");
  return v;
}

float unit_number(const json& j, std::string_view origin, const std::string& path, std::string_view what) {
  const double v = finite_number(j, origin, path);
  if (v < 0.0 || v > 1.0) fail(origin, path + ": " + std::string(what) + " " + number_text(v) + " is outside [0,1]");
  return static_cast<float>(v);
}

std::string string_value(const json& j, std::string_view origin, const std::string& path) {
  if (!j.is_string()) fail(origin, path + ": expected a string, got " + j.type_name());
  return j.get<std::string>();
}

template <class Point>
void check_sorted(const std::vector<Point>& points, std::string_view origin, const std::string& path,
                  std::size_t stride = 1) {
  for (std::size_t i = 1; i < points.size(); ++i)
    if (points[i].density < points[i - 1].density)
      fail(origin, path + "[" + std::to_string(i * stride) + "]: density " + number_text(points[i].density) +
                       " is less than the previous point's " + number_text(points[i - 1].density) +
                       " (points must be sorted by density)");
}

// Our schema's "colors": [[d, r, g, b], ...] or "opacity": [[d, a], ...].
const json& point_list(const json& j, std::string_view origin, const std::string& path) {
  if (!j.is_array()) fail(origin, path + ": expected an array of points, got " + j.type_name());
  if (j.empty()) fail(origin, path + ": is empty (at least one point is needed)");
  return j;
}

const json& point_tuple(const json& j, std::size_t arity, std::string_view shape, std::string_view origin,
                        const std::string& path) {
  if (!j.is_array() || j.size() != arity)
    fail(origin, path + ": expected " + std::string(shape) + ", got " +
                     (j.is_array() ? "an array of " + std::to_string(j.size()) : std::string(j.type_name())));
  return j;
}

std::vector<OpacityPoint> opacity_from_our_schema(const json& list, std::string_view origin) {
  std::vector<OpacityPoint> points;
  for (std::size_t i = 0; i < point_list(list, origin, "opacity").size(); ++i) {
    const std::string path = "opacity[" + std::to_string(i) + "]";
    const json& p = point_tuple(list[i], 2, "[density, alpha]", origin, path);
    points.push_back({unit_number(p[0], origin, path + "[0]", "density"), unit_number(p[1], origin, path + "[1]", "alpha")});
  }
  check_sorted(points, origin, "opacity");
  return points;
}

std::vector<ColorPoint> colors_from_our_schema(const json& list, std::string_view origin) {
  std::vector<ColorPoint> points;
  for (std::size_t i = 0; i < point_list(list, origin, "colors").size(); ++i) {
    const std::string path = "colors[" + std::to_string(i) + "]";
    const json& p = point_tuple(list[i], 4, "[density, r, g, b]", origin, path);
    ColorPoint point{unit_number(p[0], origin, path + "[0]", "density"), {}};
    for (int c = 0; c < 3; ++c)
      point.rgb[c] = unit_number(p[std::size_t(c) + 1], origin, path + "[" + std::to_string(c + 1) + "]", "colour component");
    points.push_back(point);
  }
  check_sorted(points, origin, "colors");
  return points;
}

Colormap colormap_named(const std::string& name, std::string_view origin, const std::string& path) {
  const auto map = find_colormap(name);
  if (!map) fail(origin, path + shown(name) + ": unknown colormap; expected one of " + colormap_names_joined("|"));
  return *map;
}

std::vector<OpacityPoint> default_opacity() { return parse_opacity_points(kDefaultOpacityPoints, "default opacity"); }

TransferFunction from_our_schema(const json& j, std::string_view origin) {
  static constexpr std::string_view kKeys[] = {"name", "description", "colors", "colormap", "color_space", "opacity"};
  for (const auto& item : j.items())
    if (std::find(std::begin(kKeys), std::end(kKeys), item.key()) == std::end(kKeys))
      fail(origin, "unknown key " + shown(item.key()) + "; expected name, description, colors, colormap, color_space, opacity");
  const bool has_colors = j.contains("colors"), has_colormap = j.contains("colormap");
  if (has_colors == has_colormap)
    fail(origin, has_colors ? "give either \"colors\" or \"colormap\", not both"
                            : "no colours: give \"colors\" or \"colormap\" (or use a ParaView export with \"RGBPoints\")");

  TransferFunction tf;
  tf.description = j.contains("name") ? string_value(j["name"], origin, "name") : std::string(origin);
  if (j.contains("description")) string_value(j["description"], origin, "description");
  if (has_colors) {
    std::string space = "srgb";
    if (j.contains("color_space")) space = string_value(j["color_space"], origin, "color_space");
    if (space != "srgb" && space != "linear")
      fail(origin, "color_space " + shown(space) + ": expected \"srgb\" or \"linear\"");
    tf.colors = colors_from_our_schema(j["colors"], origin);
    if (space == "srgb") tf.colors = decode_display_colors(tf.colors);
  } else {
    if (j.contains("color_space"))
      fail(origin, "color_space applies to \"colors\"; a colormap's values are always sRGB");
    const Colormap map = colormap_named(string_value(j["colormap"], origin, "colormap"), origin, "colormap ");
    tf.colors = transfer_function_from_colormap(map, {}).colors;
  }
  tf.opacity = j.contains("opacity") ? opacity_from_our_schema(j["opacity"], origin) : default_opacity();
  return tf;
}

// ParaView: {"RGBPoints": [x, r, g, b, ...], "Points": [x, a, midpoint, sharpness, ...], ...}.
std::vector<double> flat_numbers(const json& j, std::size_t stride, std::string_view origin, const std::string& path) {
  if (!j.is_array()) fail(origin, path + ": expected an array of numbers, got " + j.type_name());
  if (j.empty()) fail(origin, path + ": is empty (at least one point is needed)");
  if (j.size() % stride != 0)
    fail(origin, path + ": has " + std::to_string(j.size()) + " numbers, not a multiple of " + std::to_string(stride));
  std::vector<double> values;
  for (std::size_t i = 0; i < j.size(); ++i) values.push_back(finite_number(j[i], origin, path + "[" + std::to_string(i) + "]"));
  for (std::size_t i = stride; i < values.size(); i += stride)
    if (values[i] < values[i - stride])
      fail(origin, path + "[" + std::to_string(i) + "]: x " + number_text(values[i]) + " is less than the previous point's " +
                       number_text(values[i - stride]) + " (points must be sorted)");
  return values;
}

float unit_value(double v, std::string_view origin, const std::string& path, std::string_view what) {
  if (v < 0.0 || v > 1.0) fail(origin, path + ": " + std::string(what) + " " + number_text(v) + " is outside [0,1]");
  return static_cast<float>(v);
}

TransferFunction from_paraview(const json& j, std::string_view origin, const std::string& at) {
  if (!j.is_object()) fail(origin, at + ": expected a ParaView colour-map object, got " + j.type_name());
  if (!j.contains("RGBPoints"))
    fail(origin, at + (at.empty() ? "" : ": ") + "no \"RGBPoints\" (indexed/categorical ParaView maps are not supported)");
  const std::string prefix = at.empty() ? "" : at + ".";
  if (j.contains("ColorSpace")) {
    // ParaView's interpolation space. Only RGB is implemented; the others are read as RGB.
    static constexpr std::string_view kSpaces[] = {"RGB", "HSV", "Lab", "Diverging", "Lab/CIEDE2000", "Step"};
    const std::string space = string_value(j["ColorSpace"], origin, prefix + "ColorSpace");
    if (std::find(std::begin(kSpaces), std::end(kSpaces), space) == std::end(kSpaces))
      fail(origin, prefix + "ColorSpace " + shown(space) + ": unknown; expected RGB, HSV, Lab, Diverging, Lab/CIEDE2000 or Step");
  }
  const std::vector<double> rgb = flat_numbers(j["RGBPoints"], 4, origin, prefix + "RGBPoints");
  std::vector<double> alpha;
  if (j.contains("Points")) alpha = flat_numbers(j["Points"], 4, origin, prefix + "Points");

  // ParaView's x are data values: one range over both lists, so colour and opacity stay aligned.
  double lo = rgb.front(), hi = rgb[rgb.size() - 4];
  if (!alpha.empty()) {
    lo = std::min(lo, alpha.front());
    hi = std::max(hi, alpha[alpha.size() - 4]);
  }
  if (!(hi > lo)) fail(origin, prefix + "RGBPoints: every point is at x = " + number_text(lo) + ", so there is no range to rescale to [0,1]");
  const auto rescaled = [lo, hi](double x) { return clamp_unit(static_cast<float>((x - lo) / (hi - lo))); };

  TransferFunction tf;
  tf.description = j.contains("Name") ? string_value(j["Name"], origin, prefix + "Name") : std::string(origin);
  for (std::size_t i = 0; i < rgb.size(); i += 4) {
    ColorPoint p{rescaled(rgb[i]), {}};
    for (std::size_t c = 0; c < 3; ++c)
      p.rgb[int(c)] = unit_value(rgb[i + 1 + c], origin, prefix + "RGBPoints[" + std::to_string(i + 1 + c) + "]", "colour component");
    tf.colors.push_back(p);
  }
  tf.colors = decode_display_colors(tf.colors);
  if (alpha.empty()) {
    tf.opacity = default_opacity();
  } else {
    for (std::size_t i = 0; i < alpha.size(); i += 4) {
      const std::string path = prefix + "Points[" + std::to_string(i + 2) + "]";
      if (alpha[i + 2] != 0.5 || alpha[i + 3] != 0.0)
        fail(origin, path + ": midpoint " + number_text(alpha[i + 2]) + ", sharpness " + number_text(alpha[i + 3]) +
                         ": only linear segments (0.5, 0) are supported");
      tf.opacity.push_back({rescaled(alpha[i]), unit_value(alpha[i + 1], origin, prefix + "Points[" + std::to_string(i + 1) + "]", "alpha")});
    }
  }
  return tf;
}

std::string_view trimmed(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// One number of "D:A", the whole field or nothing (std::from_chars: no locale, no leading '+').
std::optional<double> parse_number(std::string_view field) noexcept {
  field = trimmed(field);
  double v = 0;
  const auto [end, error] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (field.empty() || error != std::errc() || end != field.data() + field.size()) return std::nullopt;
  return v;
}

}  // namespace

// ---- Evaluation

glm::vec4 TransferFunction::evaluate(float density) const noexcept {
  const float x = clamp_unit(density);
  const glm::vec3 rgb = colors.empty() ? glm::vec3(0.0f) : interpolate(colors, x, &ColorPoint::rgb);
  return {rgb, alpha(x)};
}

float TransferFunction::alpha(float density) const noexcept {
  return opacity.empty() ? 0.0f : interpolate(opacity, clamp_unit(density), &OpacityPoint::alpha);
}

float srgb_to_linear(float encoded) noexcept {
  if (encoded <= 0.04045f) return encoded / 12.92f;
  return std::min(1.0f, std::pow((encoded + 0.055f) / 1.055f, 2.4f));  // no float overshoot past 1
}

// ---- Builders

std::vector<OpacityPoint> parse_opacity_points(std::string_view text, std::string_view option) {
  const std::string origin = std::string(option) + " " + shown(text);
  if (trimmed(text).empty()) fail(origin, "no points; expected D:A,D:A,... with D and A in [0,1]");
  std::vector<OpacityPoint> points;
  std::size_t start = 0;
  for (int index = 1;; ++index) {
    const std::size_t comma = text.find(',', start);
    const std::string_view item = text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    const std::string where = "point " + std::to_string(index) + " " + shown(item);
    const std::size_t colon = item.find(':');
    if (colon == std::string_view::npos) fail(origin, where + ": expected D:A (density:alpha)");
    const auto density = parse_number(item.substr(0, colon));
    const auto alpha = parse_number(item.substr(colon + 1));
    if (!density) fail(origin, where + ": the density is not a number");
    if (!alpha) fail(origin, where + ": the alpha is not a number");
    if (!std::isfinite(*density) || *density < 0.0 || *density > 1.0)
      fail(origin, where + ": density " + number_text(*density) + " is outside [0,1]");
    if (!std::isfinite(*alpha) || *alpha < 0.0 || *alpha > 1.0)
      fail(origin, where + ": alpha " + number_text(*alpha) + " is outside [0,1]");
    const OpacityPoint point{static_cast<float>(*density), static_cast<float>(*alpha)};
    if (!points.empty() && point.density < points.back().density)
      fail(origin, where + ": density is less than the previous point's " + number_text(points.back().density) +
                       " (densities must be non-decreasing)");
    points.push_back(point);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return points;
}

TransferFunction transfer_function_from_colormap(const Colormap& map, std::vector<OpacityPoint> opacity) {
  std::vector<ColorPoint> display;
  for (std::size_t i = 0; i < map.size; ++i) display.push_back({map.position(i), map.color(i)});
  TransferFunction tf;
  tf.colors = decode_display_colors(display);
  tf.opacity = std::move(opacity);
  tf.description = std::string(map.name);
  return tf;
}

TransferFunction make_preset_transfer_function(std::string_view colormap_name,
                                               std::optional<std::string_view> opacity_points) {
  const auto map = find_colormap(colormap_name);
  if (!map)
    fail("--colormap " + shown(colormap_name), "unknown colormap; expected one of " + colormap_names_joined("|"));
  const std::string_view points_text = opacity_points.value_or(kDefaultOpacityPoints);
  TransferFunction tf = transfer_function_from_colormap(*map, parse_opacity_points(points_text));
  tf.description += ", opacity " + std::string(points_text);
  return tf;
}

TransferFunction transfer_function_from_json(const json& j, std::string_view origin) {
  TransferFunction tf;
  if (j.is_array()) {
    if (j.empty()) fail(origin, "an empty array (a ParaView export holds at least one colour map)");
    tf = from_paraview(j[0], origin, "[0]");
  } else if (j.is_object()) {
    tf = j.contains("RGBPoints") ? from_paraview(j, origin, "") : from_our_schema(j, origin);
  } else {
    fail(origin, std::string("expected a transfer-function object or a ParaView colour-map array, got ") + j.type_name());
  }
  validate(tf, origin);  // the builders' guarantee, checked once more on the way out
  return tf;
}

TransferFunction parse_transfer_function_json(std::string_view text, std::string_view origin) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    // parse_error, or out_of_range for a number like 1e999. "[json.exception.parse_error.101]
    // parse error at line 1, column 2: ..." is shown without the bracketed tag.
    std::string message = e.what();
    if (const auto tag_end = message.find("] "); message.rfind("[json.exception", 0) == 0 && tag_end != std::string::npos)
      message.erase(0, tag_end + 2);
    std::replace(message.begin(), message.end(), '\n', ' ');
    fail(origin, "invalid JSON: " + message);
  }
  return transfer_function_from_json(j, origin);
}

TransferFunction load_transfer_function(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) fail(path, "is a directory, not a transfer-function file");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the transfer-function file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) fail(path, "cannot read the transfer-function file");
  return parse_transfer_function_json(text.str(), path);
}

void validate(const TransferFunction& tf, std::string_view origin) {
  if (tf.colors.empty()) fail(origin, "the transfer function has no colour points");
  if (tf.opacity.empty()) fail(origin, "the transfer function has no opacity points");
  const auto in_unit = [](float v) { return v >= 0.0f && v <= 1.0f; };  // false for NaN
  for (std::size_t i = 0; i < tf.colors.size(); ++i) {
    const ColorPoint& p = tf.colors[i];
    if (!in_unit(p.density) || !in_unit(p.rgb.x) || !in_unit(p.rgb.y) || !in_unit(p.rgb.z))
      fail(origin, "colour point " + std::to_string(i) + " has a value outside [0,1]");
  }
  for (std::size_t i = 0; i < tf.opacity.size(); ++i)
    if (!in_unit(tf.opacity[i].density) || !in_unit(tf.opacity[i].alpha))
      fail(origin, "opacity point " + std::to_string(i) + " has a value outside [0,1]");
  check_sorted(tf.colors, origin, "colour points");
  check_sorted(tf.opacity, origin, "opacity points");
}

}  // namespace vr
