// Transfer functions and colormap presets: the presets against numbers read from their published
// sources (written here literally, not taken from the generated tables), piecewise-linear
// evaluation, both JSON schemas, every input error, the LUT rule and the opacity bounds.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "reference/raymarch.h"
#include "render/lut.h"
#include "scene/colormaps.h"
#include "scene/settings.h"
#include "scene/transfer_function.h"
#include "util/error.h"

using namespace vr;
using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

Colormap preset(const char* name) {
  const auto map = find_colormap(name);
  REQUIRE(map);
  return *map;
}

// The colormap at x against three published numbers.
void check_color(const Colormap& map, float x, double r, double g, double b, double margin = 1e-6) {
  INFO(map.name << " at x = " << x);
  const glm::vec3 c = sample_colormap(map, x);
  CHECK(c.x == Approx(r).margin(margin));
  CHECK(c.y == Approx(g).margin(margin));
  CHECK(c.z == Approx(b).margin(margin));
}

void check_vec(const glm::vec3& got, const glm::vec3& want, double margin = 1e-6) {
  CHECK(got.x == Approx(want.x).margin(margin));
  CHECK(got.y == Approx(want.y).margin(margin));
  CHECK(got.z == Approx(want.z).margin(margin));
}

glm::vec3 decoded(float r, float g, float b) { return {srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b)}; }

TransferFunction parse(const std::string& json) { return parse_transfer_function_json(json, "test.json"); }

// Parsing `json` throws an InputError whose one-line message starts with the file name and
// contains `expected`.
void check_rejected(const std::string& json, const std::string& expected) {
  INFO("JSON: " << json);
  try {
    parse(json);
    FAIL("accepted");
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, StartsWith("test.json: ") && Contains(expected));
    CHECK(message.find('\n') == std::string::npos);
    CHECK(e.exit_code() == kExitBadInput);
  }
}

void check_points_rejected(const std::string& text, const std::string& expected) {
  INFO("--opacity-points " << text);
  try {
    parse_opacity_points(text);
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), StartsWith("--opacity-points '") && Contains(expected));
  }
}

constexpr float at(int entry) { return static_cast<float>(entry) / 255.0f; }

}  // namespace

// ---- Presets against their published values

TEST_CASE("every preset name is found, in the documented order, and nothing else is", "[tf]") {
  for (const auto name : kColormapNames) {
    const auto map = find_colormap(name);
    REQUIRE(map);
    CHECK(map->name == name);
    CHECK(!map->source.empty());
  }
  CHECK(colormap_names_joined("|") == "jet|viridis|magma|inferno|plasma|turbo|gray|coolwarm");
  CHECK_FALSE(find_colormap("Viridis"));
  CHECK_FALSE(find_colormap(""));
  CHECK_FALSE(find_colormap("parula"));
}

TEST_CASE("preset tables: sizes, increasing positions from 0 to 1, colours in [0,1]", "[tf]") {
  CHECK(preset("viridis").size == 256);
  CHECK(preset("magma").size == 256);
  CHECK(preset("inferno").size == 256);
  CHECK(preset("plasma").size == 256);
  CHECK(preset("turbo").size == 256);
  CHECK(preset("coolwarm").size == 33);  // Moreland's CoolWarmFloat33
  CHECK(preset("gray").size == 2);
  for (const auto name : kColormapNames) {
    const Colormap map = preset(std::string(name).c_str());
    INFO(name);
    CHECK(map.position(0) == 0.0f);
    CHECK(map.position(map.size - 1) == 1.0f);
    for (std::size_t i = 0; i < map.size; ++i) {
      if (i > 0) CHECK(map.position(i) > map.position(i - 1));
      for (int c = 0; c < 3; ++c) CHECK((map.color(i)[c] >= 0.0f && map.color(i)[c] <= 1.0f));
      check_vec(sample_colormap(map, map.position(i)), map.color(i), 0.0);  // control points exactly
    }
  }
}

TEST_CASE("viridis matches matplotlib's _viridis_data", "[tf]") {
  const Colormap map = preset("viridis");
  check_color(map, 0.0f, 0.267004, 0.004874, 0.329415);
  check_color(map, at(64), 0.229739, 0.322361, 0.545706);
  check_color(map, at(127), 0.128729, 0.563265, 0.551229);
  check_color(map, at(128), 0.127568, 0.566949, 0.550556);
  check_color(map, 1.0f, 0.993248, 0.906157, 0.143936);
  // x = 0.5 is halfway between entries 127 and 128.
  check_color(map, 0.5f, (0.128729 + 0.127568) / 2, (0.563265 + 0.566949) / 2, (0.551229 + 0.550556) / 2);
}

TEST_CASE("magma, inferno and plasma match matplotlib's _cm_listed tables", "[tf]") {
  const Colormap magma = preset("magma");
  check_color(magma, 0.0f, 0.001462, 0.000466, 0.013866);
  check_color(magma, at(64), 0.316654, 0.071690, 0.485380);
  check_color(magma, at(128), 0.716387, 0.214982, 0.475290);
  check_color(magma, 1.0f, 0.987053, 0.991438, 0.749504);
  const Colormap inferno = preset("inferno");
  check_color(inferno, 0.0f, 0.001462, 0.000466, 0.013866);
  check_color(inferno, at(64), 0.341500, 0.062325, 0.429425);
  check_color(inferno, at(128), 0.735683, 0.215906, 0.330245);
  check_color(inferno, 1.0f, 0.988362, 0.998364, 0.644924);
  const Colormap plasma = preset("plasma");
  check_color(plasma, 0.0f, 0.050383, 0.029803, 0.527975);
  check_color(plasma, at(64), 0.494877, 0.011990, 0.657865);
  check_color(plasma, at(128), 0.798216, 0.280197, 0.469538);
  check_color(plasma, 1.0f, 0.940015, 0.975158, 0.131326);
}

TEST_CASE("turbo matches Google's published table", "[tf]") {
  const Colormap map = preset("turbo");
  check_color(map, 0.0f, 0.18995, 0.07176, 0.23217);
  check_color(map, at(64), 0.15844, 0.73551, 0.92305);
  check_color(map, at(128), 0.64362, 0.98999, 0.23356);
  check_color(map, 1.0f, 0.47960, 0.01583, 0.01055);
  // Google's 8-bit sRGB table (turbo_srgb_bytes) starts at (48, 18, 59) and ends at (122, 4, 3).
  check_color(map, 0.0f, 48 / 255.0, 18 / 255.0, 59 / 255.0, 0.5 / 255);
  check_color(map, 1.0f, 122 / 255.0, 4 / 255.0, 3 / 255.0, 0.5 / 255);
}

TEST_CASE("coolwarm matches Moreland's CoolWarmFloat33 (matplotlib _coolwarm_data)", "[tf]") {
  const Colormap map = preset("coolwarm");
  check_color(map, 0.0f, 0.2298057, 0.298717966, 0.753683153);
  check_color(map, 0.25f, 0.552953156, 0.688929332, 0.995375608);
  check_color(map, 0.5f, 0.865395197, 0.86541021, 0.865395561);
  check_color(map, 1.0f, 0.705673158, 0.01555616, 0.150232812);
  // The paper's 8-bit table: (59, 76, 192), (221, 221, 221), (180, 4, 38).
  check_color(map, 0.0f, 59 / 255.0, 76 / 255.0, 192 / 255.0, 0.5 / 255);
  check_color(map, 0.5f, 221 / 255.0, 221 / 255.0, 221 / 255.0, 0.5 / 255);
  check_color(map, 1.0f, 180 / 255.0, 4 / 255.0, 38 / 255.0, 0.5 / 255);
}

TEST_CASE("jet follows matplotlib's _jet_data segments", "[tf]") {
  // red (0,0) (0.35,0) (0.66,1) (0.89,1) (1,0.5); green (0,0) (0.125,0) (0.375,1) (0.64,1)
  // (0.91,0) (1,0); blue (0,0.5) (0.11,1) (0.34,1) (0.65,0) (1,0).
  const Colormap map = preset("jet");
  check_color(map, 0.0f, 0.0, 0.0, 0.5);
  check_color(map, 0.11f, 0.0, 0.0, 1.0);
  check_color(map, 0.125f, 0.0, 0.0, 1.0);
  check_color(map, 0.25f, 0.0, 0.5, 1.0);
  check_color(map, 0.5f, 0.15 / 0.31, 1.0, 1.0 - 0.16 / 0.31);
  check_color(map, 0.66f, 1.0, 1.0 - 0.02 / 0.27, 0.0);
  check_color(map, 0.89f, 1.0, 1.0 - 0.25 / 0.27, 0.0);
  check_color(map, 1.0f, 0.5, 0.0, 0.0);
}

TEST_CASE("gray is the identity", "[tf]") {
  const Colormap map = preset("gray");
  for (float x : {0.0f, 0.1f, 0.5f, 0.73f, 1.0f}) check_color(map, x, x, x, x);
}

TEST_CASE("sample_colormap clamps to [0,1], reads NaN as 0 and interpolates linearly", "[tf]") {
  for (const auto name : kColormapNames) {
    const Colormap map = preset(std::string(name).c_str());
    INFO(name);
    check_vec(sample_colormap(map, -0.5f), map.color(0), 0.0);
    check_vec(sample_colormap(map, -kInf), map.color(0), 0.0);
    check_vec(sample_colormap(map, kNaN), map.color(0), 0.0);
    check_vec(sample_colormap(map, 1.5f), map.color(map.size - 1), 0.0);
    check_vec(sample_colormap(map, kInf), map.color(map.size - 1), 0.0);
    // A quarter of the way from control point i to i + 1 (gray has only 0 and 1).
    const std::size_t i = map.size > 2 ? 1 : 0;
    const float x = map.position(i) + 0.25f * (map.position(i + 1) - map.position(i));
    check_vec(sample_colormap(map, x), map.color(i) + 0.25f * (map.color(i + 1) - map.color(i)), 1e-6);
  }
}

// ---- Evaluation

TEST_CASE("srgb_to_linear is the IEC 61966-2-1 curve", "[tf]") {
  CHECK(srgb_to_linear(0.0f) == 0.0f);
  CHECK(srgb_to_linear(1.0f) == Approx(1.0f));
  CHECK(srgb_to_linear(0.04045f) == Approx(0.0031308).margin(1e-6));
  CHECK(srgb_to_linear(0.5f) == Approx(0.214041).margin(1e-6));
  CHECK(srgb_to_linear(0.02f) == Approx(0.02 / 12.92));
}

TEST_CASE("evaluate is piecewise-linear between control points and constant outside", "[tf]") {
  const TransferFunction tf = parse(R"({"color_space": "linear",
      "colors": [[0.2, 1, 0, 0], [0.6, 0, 0, 1]],
      "opacity": [[0, 0], [0.5, 1], [1, 0.5]]})");
  REQUIRE(tf.colors.size() == 2);
  check_vec(glm::vec3(tf.evaluate(0.4f)), {0.5f, 0.0f, 0.5f});
  check_vec(glm::vec3(tf.evaluate(0.3f)), {0.75f, 0.0f, 0.25f});
  CHECK(tf.evaluate(0.25f).w == Approx(0.5f));
  CHECK(tf.evaluate(0.75f).w == Approx(0.75f));
  CHECK(tf.alpha(0.5f) == 1.0f);
  // Constant beyond the first and last point, and clamped density.
  check_vec(glm::vec3(tf.evaluate(0.1f)), {1, 0, 0}, 0.0);
  check_vec(glm::vec3(tf.evaluate(0.9f)), {0, 0, 1}, 0.0);
  CHECK(tf.evaluate(-3.0f) == tf.evaluate(0.0f));
  CHECK(tf.evaluate(7.0f) == tf.evaluate(1.0f));
  CHECK(tf.evaluate(1.0f).w == 0.5f);
  CHECK(tf.evaluate(kInf) == tf.evaluate(1.0f));
  CHECK(tf.evaluate(-kInf) == tf.evaluate(0.0f));
  // NaN reads as 0, like sample_colormap.
  CHECK(tf.evaluate(kNaN) == tf.evaluate(0.0f));
}

TEST_CASE("equal densities make a step; at the step the later point wins", "[tf]") {
  const TransferFunction tf = parse(R"({"colors": [[0, 0, 0, 0]], "opacity": [[0.5, 0.1], [0.5, 0.9]]})");
  CHECK(tf.alpha(0.49f) == 0.1f);
  CHECK(tf.alpha(0.5f) == 0.9f);
  CHECK(tf.alpha(0.51f) == 0.9f);
  CHECK(tf.alpha(0.0f) == 0.1f);
  CHECK(reference::max_alpha(tf, 0.0f, 0.5f) == 0.9f);
  CHECK(reference::max_alpha(tf, 0.0f, 0.4f) == 0.1f);
}

TEST_CASE("a single control point is a constant; an empty list evaluates to zero", "[tf]") {
  const TransferFunction tf = parse(R"({"color_space": "linear", "colors": [[0.3, 0.2, 0.4, 0.6]], "opacity": [[0.8, 0.25]]})");
  for (float d : {0.0f, 0.3f, 1.0f}) {
    check_vec(glm::vec3(tf.evaluate(d)), {0.2f, 0.4f, 0.6f}, 0.0);
    CHECK(tf.alpha(d) == 0.25f);
  }
  const TransferFunction empty;
  CHECK(empty.evaluate(0.5f) == glm::vec4(0.0f));
  CHECK(reference::max_alpha(empty, 0.0f, 1.0f) == 0.0f);
}

TEST_CASE("sRGB colours interpolate as display values, then decode to linear", "[tf]") {
  const TransferFunction tf = parse(R"({"colors": [[0, 0, 0, 0], [1, 1, 0.5, 1]]})");
  CHECK(tf.colors.size() == 256);  // resampled at every 1/255
  check_vec(glm::vec3(tf.evaluate(0.0f)), {0, 0, 0}, 0.0);
  check_vec(glm::vec3(tf.evaluate(1.0f)), {1.0f, 0.214041f, 1.0f});
  // Display value 0.5 at density 0.5 is linear 0.214041 (to within the 1/255 resampling).
  check_vec(glm::vec3(tf.evaluate(0.5f)), {0.214041f, srgb_to_linear(0.25f), 0.214041f}, 1e-4);
  // "linear" keeps the values and the points.
  const TransferFunction raw = parse(R"({"color_space": "linear", "colors": [[0, 0, 0, 0], [1, 1, 0.5, 1]]})");
  CHECK(raw.colors.size() == 2);
  check_vec(glm::vec3(raw.evaluate(0.5f)), {0.5f, 0.25f, 0.5f});
}

// ---- Presets as transfer functions, and --opacity-points

TEST_CASE("a preset TF is the decoded colormap with the default ramp 0:0,1:1", "[tf]") {
  const TransferFunction tf = make_preset_transfer_function("viridis");
  CHECK(tf.description == "viridis, opacity 0:0,1:1");
  CHECK(tf.colors.size() == 256);
  check_vec(glm::vec3(tf.evaluate(0.0f)), decoded(0.267004f, 0.004874f, 0.329415f));
  check_vec(glm::vec3(tf.evaluate(1.0f)), decoded(0.993248f, 0.906157f, 0.143936f));
  check_vec(glm::vec3(tf.evaluate(at(128))), decoded(0.127568f, 0.566949f, 0.550556f));
  CHECK(tf.alpha(0.0f) == 0.0f);
  CHECK(tf.alpha(0.3f) == Approx(0.3f));
  CHECK(tf.alpha(1.0f) == 1.0f);

  const TransferFunction cw = make_preset_transfer_function("coolwarm", "0:0.5, 1:0.5");
  check_vec(glm::vec3(cw.evaluate(0.5f)), decoded(0.865395197f, 0.86541021f, 0.865395561f));
  check_vec(glm::vec3(cw.evaluate(1.0f)), decoded(0.705673158f, 0.01555616f, 0.150232812f));
  CHECK(cw.alpha(0.7f) == 0.5f);
  CHECK(cw.description == "coolwarm, opacity 0:0.5, 1:0.5");

  // jet's break point 0.35 is kept exactly.
  const TransferFunction jet = make_preset_transfer_function("jet");
  check_vec(glm::vec3(jet.evaluate(0.35f)), decoded(0.0f, 0.9f, 1.0f - 0.01f / 0.31f), 1e-6);
  for (const auto name : kColormapNames) CHECK_NOTHROW(validate(make_preset_transfer_function(name), name));
}

TEST_CASE("an unknown preset is an input error naming --colormap", "[tf]") {
  CHECK_THROWS_AS(make_preset_transfer_function("parula"), InputError);
  CHECK_THROWS_WITH(make_preset_transfer_function("parula"),
                    StartsWith("--colormap 'parula': unknown colormap") && Contains("jet|viridis|"));
  CHECK_THROWS_WITH(make_preset_transfer_function("viridis", "0:2"), StartsWith("--opacity-points '0:2'"));
}

TEST_CASE("opacity points D:A,D:A parse with spaces, steps and a single point", "[tf]") {
  auto points = parse_opacity_points(" 0:0, 0.25 : 0.5 ,0.25:0.75,1:1e-1");
  REQUIRE(points.size() == 4);
  CHECK(points[1].density == 0.25f);
  CHECK(points[1].alpha == 0.5f);
  CHECK(points[2].alpha == 0.75f);
  CHECK(points[3].alpha == 0.1f);
  points = parse_opacity_points("0.5:0.2");
  REQUIRE(points.size() == 1);
  CHECK(points[0].alpha == 0.2f);
  CHECK(parse_opacity_points(kDefaultOpacityPoints).size() == 2);
}

TEST_CASE("malformed opacity points are input errors naming the point", "[tf]") {
  check_points_rejected("", "no points");
  check_points_rejected("   ", "no points");
  check_points_rejected("0:0,", "point 2 '': expected D:A");
  check_points_rejected(",0:0", "point 1 '': expected D:A");
  check_points_rejected("0:0,,1:1", "point 2");
  check_points_rejected("0.5", "point 1 '0.5': expected D:A");
  check_points_rejected("0;1", "expected D:A");
  check_points_rejected("a:1", "the density is not a number");
  check_points_rejected(":1", "the density is not a number");
  check_points_rejected("0:", "the alpha is not a number");
  check_points_rejected("0:b", "the alpha is not a number");
  check_points_rejected("0:0:0", "the alpha is not a number");
  check_points_rejected("0.5x:1", "the density is not a number");
  check_points_rejected("+0.5:1", "the density is not a number");
  check_points_rejected("1.5:0", "density 1.5 is outside [0,1]");
  check_points_rejected("-0.1:0", "density -0.1 is outside [0,1]");
  check_points_rejected("0:1.5", "alpha 1.5 is outside [0,1]");
  check_points_rejected("0:-1", "alpha -1 is outside [0,1]");
  check_points_rejected("nan:0", "density nan is outside [0,1]");
  check_points_rejected("0:nan", "alpha nan is outside [0,1]");
  check_points_rejected("0:inf", "alpha inf is outside [0,1]");
  check_points_rejected("0.5:0,0.4:1", "point 2 '0.4:1': density is less than the previous point's 0.5");
  CHECK_THROWS_WITH(parse_opacity_points("x", "scene.json: opacity_points"), StartsWith("scene.json: opacity_points 'x': "));
}

// ---- JSON: our schema

TEST_CASE("our schema: colormap + opacity, name, description, default ramp", "[tf]") {
  TransferFunction tf = parse(R"({"name": "bump", "description": "any text",
      "colormap": "magma", "opacity": [[0, 0], [0.5, 0.8], [1, 0]]})");
  CHECK(tf.description == "bump");
  check_vec(glm::vec3(tf.evaluate(1.0f)), decoded(0.987053f, 0.991438f, 0.749504f));
  CHECK(tf.alpha(0.25f) == Approx(0.4f));
  tf = parse(R"({"colors": [[0, 1, 1, 1]]})");
  CHECK(tf.description == "test.json");
  CHECK(tf.alpha(0.5f) == Approx(0.5f));  // default 0:0,1:1
  CHECK(tf.opacity.size() == 2);
  // Integers are numbers too.
  tf = parse(R"({"color_space": "linear", "colors": [[0, 1, 0, 0], [1, 0, 1, 0]], "opacity": [[0, 1]]})");
  check_vec(glm::vec3(tf.evaluate(0.5f)), {0.5f, 0.5f, 0.0f});
}

TEST_CASE("our schema: every malformed input is rejected with its JSON path", "[tf]") {
  check_rejected("{", "invalid JSON: parse error at line 1, column 2");
  check_rejected("", "invalid JSON");
  check_rejected(R"({"colors": [[0, NaN, 0, 0]]})", "invalid JSON");  // NaN is not JSON
  check_rejected(R"({"colors": [[0, 1e999, 0, 0]]})", "invalid JSON: number overflow");
  check_rejected("3", "expected a transfer-function object or a ParaView colour-map array, got number");
  check_rejected(R"("viridis")", "got string");
  check_rejected(R"({"colours": [[0, 0, 0, 0]]})", "unknown key 'colours'");
  check_rejected(R"({"opacity": [[0, 0]]})", "no colours: give \"colors\" or \"colormap\"");
  check_rejected(R"({})", "no colours");
  check_rejected(R"({"colors": [[0, 0, 0, 0]], "colormap": "jet"})", "either \"colors\" or \"colormap\", not both");
  check_rejected(R"({"colors": 3})", "colors: expected an array of points, got number");
  check_rejected(R"({"colors": []})", "colors: is empty");
  check_rejected(R"({"colors": [5]})", "colors[0]: expected [density, r, g, b], got number");
  check_rejected(R"({"colors": [[0, 1, 0]]})", "colors[0]: expected [density, r, g, b], got an array of 3");
  check_rejected(R"({"colors": [[0, 0, 0, 0], [1, 1, 1, 1, 1]]})", "colors[1]: expected [density, r, g, b], got an array of 5");
  check_rejected(R"({"colors": [[0, "1", 0, 0]]})", "colors[0][1]: expected a number, got string");
  check_rejected(R"({"colors": [[0, true, 0, 0]]})", "colors[0][1]: expected a number, got boolean");
  check_rejected(R"({"colors": [[null, 0, 0, 0]]})", "colors[0][0]: expected a number, got null");
  check_rejected(R"({"colors": [[1.5, 0, 0, 0]]})", "colors[0][0]: density 1.5 is outside [0,1]");
  check_rejected(R"({"colors": [[-0.5, 0, 0, 0]]})", "colors[0][0]: density -0.5 is outside [0,1]");
  check_rejected(R"({"colors": [[0, 0, 2, 0]]})", "colors[0][2]: colour component 2 is outside [0,1]");
  check_rejected(R"({"colors": [[0, 0, 0, -0.1]]})", "colors[0][3]: colour component -0.1 is outside [0,1]");
  check_rejected(R"({"colors": [[0.5, 0, 0, 0], [0.2, 1, 1, 1]]})",
                 "colors[1]: density 0.2 is less than the previous point's 0.5 (points must be sorted by density)");
  check_rejected(R"({"colors": [[0, 0, 0, 0]], "color_space": "hsv"})", "color_space 'hsv': expected \"srgb\" or \"linear\"");
  check_rejected(R"({"colors": [[0, 0, 0, 0]], "color_space": 1})", "color_space: expected a string, got number");
  check_rejected(R"({"colormap": "jet", "color_space": "linear"})", "color_space applies to \"colors\"");
  check_rejected(R"({"colormap": "parula"})", "colormap 'parula': unknown colormap; expected one of jet|viridis");
  check_rejected(R"({"colormap": 7})", "colormap: expected a string, got number");
  check_rejected(R"({"colormap": "jet", "opacity": []})", "opacity: is empty");
  check_rejected(R"({"colormap": "jet", "opacity": {"0": 1}})", "opacity: expected an array of points, got object");
  check_rejected(R"({"colormap": "jet", "opacity": [[0, 0, 0]]})", "opacity[0]: expected [density, alpha], got an array of 3");
  check_rejected(R"({"colormap": "jet", "opacity": [[0, 1.2]]})", "opacity[0][1]: alpha 1.2 is outside [0,1]");
  check_rejected(R"({"colormap": "jet", "opacity": [[2, 1]]})", "opacity[0][0]: density 2 is outside [0,1]");
  check_rejected(R"({"colormap": "jet", "opacity": [[0, 0], [1, 1], [0.5, 0]]})", "opacity[2]: density 0.5 is less than");
  check_rejected(R"({"colormap": "jet", "name": 3})", "name: expected a string, got number");
  check_rejected(R"({"colormap": "jet", "description": ["x"]})", "description: expected a string, got array");
}

// ---- JSON: ParaView's colour-map export

TEST_CASE("ParaView export: data-unit x rescaled by the file's own range", "[tf]") {
  const TransferFunction tf = parse(R"([{"ColorSpace": "RGB", "Name": "ct", "NanColor": [1, 1, 0],
      "RGBPoints": [-1000, 0, 0, 0,  0, 1, 0.5, 0.25,  1000, 1, 1, 1],
      "Points": [-1000, 0, 0.5, 0,  500, 0.5, 0.5, 0,  1000, 1, 0.5, 0]}])");
  CHECK(tf.description == "ct");
  check_vec(glm::vec3(tf.evaluate(0.0f)), {0, 0, 0}, 0.0);
  check_vec(glm::vec3(tf.evaluate(0.5f)), decoded(1.0f, 0.5f, 0.25f));  // x = 0 of [-1000, 1000]
  check_vec(glm::vec3(tf.evaluate(1.0f)), {1, 1, 1});
  CHECK(tf.alpha(0.75f) == Approx(0.5f));  // x = 500
  CHECK(tf.alpha(0.375f) == Approx(0.25f));

  // One range for both lists: opacity reaching beyond the colours keeps them aligned.
  const TransferFunction wide = parse(R"({"RGBPoints": [0, 0, 0, 0, 50, 1, 1, 1], "Points": [0, 0, 0.5, 0, 100, 1, 0.5, 0]})");
  CHECK(wide.description == "test.json");
  check_vec(glm::vec3(wide.evaluate(0.5f)), {1, 1, 1});
  check_vec(glm::vec3(wide.evaluate(0.25f)), decoded(0.5f, 0.5f, 0.5f), 1e-4);
  CHECK(wide.alpha(0.5f) == Approx(0.5f));

  // Without "Points": the default ramp. Only the first map of an array is used.
  const TransferFunction first = parse(R"([{"RGBPoints": [10, 0, 0, 0, 20, 0, 0, 1]}, {"RGBPoints": 5}])");
  CHECK(first.alpha(0.5f) == Approx(0.5f));
  check_vec(glm::vec3(first.evaluate(1.0f)), {0, 0, 1});
}

TEST_CASE("ParaView export: every malformed input is rejected with its JSON path", "[tf]") {
  check_rejected("[]", "an empty array");
  check_rejected("[3]", "[0]: expected a ParaView colour-map object, got number");
  check_rejected(R"([{"Name": "x", "IndexedColors": [1, 0, 0]}])", "[0]: no \"RGBPoints\"");
  check_rejected(R"([{"RGBPoints": "x"}])", "[0].RGBPoints: expected an array of numbers, got string");
  check_rejected(R"([{"RGBPoints": []}])", "[0].RGBPoints: is empty");
  check_rejected(R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1]}])", "[0].RGBPoints: has 7 numbers, not a multiple of 4");
  check_rejected(R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, "1", 1]}])", "[0].RGBPoints[6]: expected a number, got string");
  check_rejected(R"([{"RGBPoints": [0, 0, 0, 0, 1, 1, 1.5, 1]}])", "[0].RGBPoints[6]: colour component 1.5 is outside [0,1]");
  check_rejected(R"([{"RGBPoints": [5, 0, 0, 0, 1, 1, 1, 1]}])", "[0].RGBPoints[4]: x 1 is less than the previous point's 5");
  check_rejected(R"([{"RGBPoints": [3, 0, 0, 0, 3, 1, 1, 1]}])", "[0].RGBPoints: every point is at x = 3");
  check_rejected(R"([{"RGBPoints": [3, 0, 0, 0]}])", "every point is at x = 3");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.3, 0]})",
                 "Points[2]: midpoint 0.3, sharpness 0: only linear segments (0.5, 0) are supported");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.5, 1]})", "sharpness 1");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 2, 0.5, 0]})", "Points[1]: alpha 2 is outside [0,1]");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [0, 0, 0.5]})", "Points: has 3 numbers");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": []})", "Points: is empty");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Points": [1, 0, 0.5, 0, 0, 1, 0.5, 0]})", "Points[4]: x 0 is less");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "ColorSpace": "CMYK"})", "ColorSpace 'CMYK': unknown");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "ColorSpace": 0})", "ColorSpace: expected a string");
  check_rejected(R"({"RGBPoints": [0, 0, 0, 0, 1, 1, 1, 1], "Name": 0})", "Name: expected a string");
}

// ---- Files

TEST_CASE("the example TF files and the test files load", "[tf]") {
  const std::string root = VOLRENDER_SOURCE_DIR;
  const TransferFunction smoke = load_transfer_function(root + "/data/tf/smoke.json");
  CHECK(smoke.description == "smoke");
  CHECK(smoke.alpha(0.0f) == 0.0f);
  CHECK(smoke.alpha(1.0f) == Approx(0.35f));
  const TransferFunction ct = load_transfer_function(root + "/data/tf/ct.json");
  CHECK(ct.description == "ct-like");
  CHECK(ct.alpha(0.1f) == 0.0f);
  CHECK(ct.alpha(0.8f) == Approx(0.75f));

  const TransferFunction pv = load_transfer_function(root + "/tests/data/tf/paraview_export.json");
  CHECK(pv.description == "Cool to Warm (test export, data range 0..580)");
  check_vec(glm::vec3(pv.evaluate(0.5f)), decoded(0.865f, 0.865f, 0.865f));  // x = 290
  CHECK(pv.alpha(0.5f) == Approx(0.25f));
  const TransferFunction bump = load_transfer_function(root + "/tests/data/tf/ours_colormap.json");
  CHECK(bump.alpha(0.5f) == Approx(0.8f));
  CHECK(reference::max_alpha(bump, 0.0f, 0.45f) == Approx(0.4f));

  const std::string bad = root + "/tests/data/tf/bad_unsorted.json";
  CHECK_THROWS_WITH(load_transfer_function(bad), StartsWith(bad + ": opacity[2]: density 0.3 is less than"));
  CHECK_THROWS_WITH(load_transfer_function(root + "/tests/data/tf/missing.json"),
                    Contains("missing.json: cannot open the transfer-function file"));
  CHECK_THROWS_WITH(load_transfer_function(root + "/tests/data/tf"), Contains("tf: is a directory"));
  CHECK_THROWS_AS(load_transfer_function(root + "/tests/data/tf/missing.json"), InputError);
}

TEST_CASE("validate rejects hand-made TFs with NaN, out-of-range, unsorted or missing points", "[tf]") {
  TransferFunction tf = make_preset_transfer_function("gray");
  CHECK_NOTHROW(validate(tf, "hand"));
  TransferFunction bad = tf;
  bad.colors[3].rgb.y = kNaN;
  CHECK_THROWS_WITH(validate(bad, "hand"), "hand: colour point 3 has a value outside [0,1]");
  bad = tf;
  bad.opacity[0].alpha = kNaN;
  CHECK_THROWS_WITH(validate(bad, "hand"), "hand: opacity point 0 has a value outside [0,1]");
  bad = tf;
  bad.opacity[1].density = 1.5f;
  CHECK_THROWS_AS(validate(bad, "hand"), InputError);
  bad = tf;
  std::swap(bad.opacity[0], bad.opacity[1]);
  CHECK_THROWS_WITH(validate(bad, "hand"), StartsWith("hand: opacity points[1]: density 0 is less than"));
  bad = tf;
  bad.colors.clear();
  CHECK_THROWS_WITH(validate(bad, "hand"), "hand: the transfer function has no colour points");
  bad = tf;
  bad.opacity.clear();
  CHECK_THROWS_WITH(validate(bad, "hand"), "hand: the transfer function has no opacity points");
}

// ---- The LUT

TEST_CASE("bake_lut: entry i is evaluate(i/(size-1)); sizes outside [2, 65536] throw", "[tf]") {
  const TransferFunction tf = make_preset_transfer_function("turbo", "0:0,0.3:0.9,1:0.2");
  for (int size : {2, 5, 256, 1000}) {
    const auto lut = bake_lut(tf, size);
    REQUIRE(lut.size() == std::size_t(size));
    CHECK(lut.front() == tf.evaluate(0.0f));
    CHECK(lut.back() == tf.evaluate(1.0f));
    for (int i = 0; i < size; ++i) CHECK(lut[std::size_t(i)] == tf.evaluate(float(double(i) / double(size - 1))));
  }
  CHECK_THROWS_WITH(bake_lut(tf, 1), "transfer-function LUT size 1 is outside [2, 65536]");
  CHECK_THROWS_AS(bake_lut(tf, 0), InputError);
  CHECK_THROWS_AS(bake_lut(tf, -4), InputError);
  CHECK_THROWS_AS(bake_lut(tf, 65537), InputError);
  CHECK(bake_lut(tf, 65536).size() == 65536);
}

TEST_CASE("lut_sample: clamp, scale by size-1, lerp between neighbouring entries", "[tf]") {
  const std::vector<glm::vec4> lut = {{0, 0, 0, 0}, {1, 0, 0, 0.5f}, {1, 1, 0, 1}, {0, 0, 1, 0.25f}};
  CHECK(lut_sample(lut, 0.0f) == lut[0]);
  CHECK(lut_sample(lut, 1.0f / 3.0f) == lut[1]);
  CHECK(lut_sample(lut, 1.0f) == lut[3]);
  CHECK(lut_sample(lut, -1.0f) == lut[0]);
  CHECK(lut_sample(lut, 5.0f) == lut[3]);
  CHECK(lut_sample(lut, kNaN) == lut[0]);
  CHECK(lut_sample(lut, kInf) == lut[3]);
  const glm::vec4 mid = lut_sample(lut, 0.5f);  // t = 1.5: halfway between entries 1 and 2
  check_vec(glm::vec3(mid), {1.0f, 0.5f, 0.0f});
  CHECK(mid.w == Approx(0.75f));
  CHECK(lut_sample(lut, 0.9f).w == Approx(1.0f + 0.7f * (0.25f - 1.0f)));  // t = 2.7

  // A TF linear in density bakes to a LUT that reproduces it everywhere.
  const TransferFunction ramp = parse(R"({"color_space": "linear", "colors": [[0, 0, 0.2, 1], [1, 1, 0.6, 0]]})");
  const auto baked = bake_lut(ramp, 7);
  for (float d = 0.0f; d <= 1.0f; d += 0.01f) {
    const glm::vec4 a = lut_sample(baked, d), b = ramp.evaluate(d);
    for (int c = 0; c < 4; ++c) CHECK(a[c] == Approx(b[c]).margin(1e-6));
  }
}

// ---- Opacity bounds

namespace {

// A random TF with `n` opacity points, sorted, with some repeated densities (steps).
TransferFunction random_tf(std::mt19937& rng, int n) {
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  TransferFunction tf;
  tf.colors = {{0.0f, glm::vec3(1.0f)}};
  std::vector<float> d;
  for (int i = 0; i < n; ++i) d.push_back(unit(rng));
  std::sort(d.begin(), d.end());
  for (float x : d) tf.opacity.push_back({x, unit(rng)});
  return tf;
}

float dense_max(const std::function<float(float)>& f, float lo, float hi, int samples) {
  float peak = std::max(f(lo), f(hi));
  for (int i = 0; i <= samples; ++i) peak = std::max(peak, f(lo + (hi - lo) * float(i) / float(samples)));
  return peak;
}

}  // namespace

TEST_CASE("max_alpha: interior peaks, clamped ends, swapped and NaN bounds", "[tf]") {
  const TransferFunction hat = parse(R"({"colors": [[0, 0, 0, 0]], "opacity": [[0.3, 0.1], [0.5, 0.9], [0.7, 0.2]]})");
  CHECK(reference::max_alpha(hat, 0.0f, 1.0f) == 0.9f);
  CHECK(reference::max_alpha(hat, 0.45f, 0.55f) == 0.9f);           // peak inside
  CHECK(reference::max_alpha(hat, 0.0f, 0.2f) == 0.1f);             // constant before the first point
  CHECK(reference::max_alpha(hat, 0.8f, 1.0f) == 0.2f);             // constant after the last
  CHECK(reference::max_alpha(hat, 0.4f, 0.4f) == Approx(0.5f));     // a point interval: the value there
  CHECK(reference::max_alpha(hat, 0.6f, 0.4f) == reference::max_alpha(hat, 0.4f, 0.6f));
  CHECK(reference::max_alpha(hat, -5.0f, 0.3f) == 0.1f);
  CHECK(reference::max_alpha(hat, 0.6f, 9.0f) == Approx(0.55f));
  CHECK(reference::max_alpha(hat, kNaN, 0.1f) == 0.1f);             // NaN -> 0
  CHECK(reference::max_alpha(hat, 0.5f, 0.5f) == 0.9f);
}

TEST_CASE("max_alpha is exact and conservative against dense sampling", "[tf]") {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int trial = 0; trial < 200; ++trial) {
    TransferFunction tf = random_tf(rng, 1 + trial % 9);
    if (trial % 4 == 0 && tf.opacity.size() > 1) tf.opacity[1].density = tf.opacity[0].density;  // a step
    float lo = unit(rng), hi = unit(rng);
    if (lo > hi) std::swap(lo, hi);
    const float bound = reference::max_alpha(tf, lo, hi);
    // Dense samples plus the control points themselves: the exact maximum, up to the left side of
    // a step, which is only approached.
    float sampled = dense_max([&](float x) { return tf.alpha(x); }, lo, hi, 4000);
    for (const auto& p : tf.opacity)
      if (p.density >= lo && p.density <= hi) sampled = std::max(sampled, tf.alpha(p.density));
    INFO("trial " << trial << " [" << lo << ", " << hi << "]");
    CHECK(bound >= sampled);
    bool has_step = false;
    for (std::size_t i = 1; i < tf.opacity.size(); ++i) has_step |= tf.opacity[i].density == tf.opacity[i - 1].density;
    if (!has_step) CHECK(bound == Approx(sampled).margin(1e-6));
  }
}

TEST_CASE("lut_max_alpha bounds lut_sample exactly, and can exceed max_alpha of the TF", "[tf]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  for (int trial = 0; trial < 200; ++trial) {
    const TransferFunction tf = random_tf(rng, 1 + trial % 7);
    const auto lut = bake_lut(tf, 2 + trial % 40);
    const float lo = unit(rng), hi = unit(rng);
    const float bound = lut_max_alpha(lut, lo, hi);
    const auto alpha = [&](float x) { return lut_sample(lut, x).w; };
    float sampled = dense_max(alpha, std::min(lo, hi), std::max(lo, hi), 4000);
    for (std::size_t i = 0; i < lut.size(); ++i) {  // and the entries themselves, where it peaks
      const float x = float(i) / float(lut.size() - 1);
      if (x >= std::min(lo, hi) && x <= std::max(lo, hi)) sampled = std::max(sampled, alpha(x));
    }
    INFO("trial " << trial << " [" << lo << ", " << hi << "] size " << lut.size());
    CHECK(bound >= sampled);
    CHECK(bound == Approx(sampled).margin(1e-6));
  }
  // A narrow spike at 0.5 and a 3-entry LUT: the LUT leaks the spike into [0.3, 0.45].
  const TransferFunction spike = parse(R"({"colors": [[0, 0, 0, 0]], "opacity": [[0.49, 0], [0.5, 1], [0.51, 0]]})");
  const auto lut = bake_lut(spike, 3);
  CHECK(reference::max_alpha(spike, 0.3f, 0.45f) == 0.0f);
  CHECK(lut_max_alpha(lut, 0.3f, 0.45f) == Approx(0.9f));
  CHECK(lut_max_alpha(lut, 0.45f, 0.3f) == Approx(0.9f));
  CHECK(lut_max_alpha(lut, 0.0f, 1.0f) == 1.0f);
  CHECK(lut_max_alpha(lut, kNaN, 0.0f) == 0.0f);
}

// The kernel skips the table lookup below tf_zero_below: every density there must look up zero
// opacity exactly (tf_lookup's rule, written out here), and the bound must stay within two entries
// of the first density that does not.
TEST_CASE("tf_zero_below: zero opacity below it, and tight", "[tf]") {
  auto lookup_alpha = [](const std::vector<glm::vec4>& lut, float density) {
    const float x = density >= 0.0f ? std::min(density, 1.0f) : 0.0f;
    const float t = x * float(lut.size() - 1);
    const int i = std::min(int(t), int(lut.size()) - 2);
    return lut[size_t(i)].w + (t - float(i)) * (lut[size_t(i) + 1].w - lut[size_t(i)].w);
  };
  for (int size : {2, 3, 16, 256, 1024}) {
    for (int zeros : {0, 1, 2, 3, 7, 100, 1023, 1024}) {
      if (zeros > size) continue;
      std::vector<glm::vec4> lut(size_t(size), glm::vec4(0.2f, 0.3f, 0.4f, 0.5f));
      for (int i = 0; i < zeros; ++i) lut[size_t(i)].w = 0.0f;
      const float below = tf_zero_below(lut);
      INFO("size " << size << ", leading zeros " << zeros << ", bound " << below);
      if (zeros == size) {
        CHECK(below == std::numeric_limits<float>::infinity());
        continue;
      }
      if (zeros < 2) {
        CHECK(below == -std::numeric_limits<float>::infinity());
        continue;
      }
      int violations = 0;
      for (int k = 0; k <= 4000; ++k) {
        const float density = below * float(k) / 4000.0f;
        if (density < below && lookup_alpha(lut, density) != 0.0f) ++violations;
      }
      CHECK(violations == 0);
      CHECK(lookup_alpha(lut, std::nextafter(below, 0.0f)) == 0.0f);
      // The first non-zero opacity starts at (zeros - 1)/(size - 1): at most 1.5 entries away.
      CHECK(float(zeros - 1) / float(size - 1) - below <= 1.5f / float(size - 1) + 1e-6f);
      CHECK(lookup_alpha(lut, float(zeros - 1) / float(size - 1) + 0.5f / float(size - 1)) > 0.0f);
    }
  }
}
