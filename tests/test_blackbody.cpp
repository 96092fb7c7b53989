// Emission colours of --classifier media (docs/media.md "Emission colours"): the CIE 1931 table
// against published values, black-body chromaticities against the published Planckian locus
// (both the device path's render/emission_table and the reference's reference/blackbody), the
// gamut rule's luminance, the device table against the reference entry by entry, and the
// errors. Published numbers are written here literally, never taken from the code under test.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "reference/blackbody.h"
#include "render/emission_table.h"
#include "scene/cie1931.h"
#include "scene/colormaps.h"
#include "scene/settings.h"
#include "util/error.h"

using namespace vr;
using Catch::Matchers::Contains;

namespace {

const double* cmf_at(int nm) {
  REQUIRE(nm >= cie1931::kFirstNm);
  REQUIRE(nm <= cie1931::kLastNm);
  return cie1931::kObserver[nm - cie1931::kFirstNm];
}

double luminance(glm::vec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }  // Rec.709

RenderSettings::Media media_with(const std::string& map, float k0 = 800.0f, float k1 = 2500.0f) {
  RenderSettings::Media m;
  m.emission_map = map;
  m.blackbody_kelvin = {k0, k1};
  return m;
}

// The published Planckian locus in CIE 1931 xy (2-degree observer): John Walker, "Colour
// Rendering of Spectra" (specrend.c, public domain, fourmilab.ch/documents/specrend/), the
// program's printed table, 4 decimals; it integrates the CIE 1931 5 nm table over 380..780 nm.
// (The brief's 6500 K value, y = 0.3236, integrates the same observer over 360..830 nm.)
struct LocusPoint {
  double kelvin, x, y;
};
constexpr LocusPoint kWalkerLocus[] = {
    {1000, 0.6528, 0.3444}, {1500, 0.5857, 0.3931}, {2000, 0.5267, 0.4133}, {2500, 0.4770, 0.4137},
    {3000, 0.4369, 0.4041}, {4000, 0.3805, 0.3768}, {5000, 0.3451, 0.3516}, {6500, 0.3135, 0.3237},
    {10000, 0.2807, 0.2884},
};
// Walker's rounding (5e-5) plus his 380..780 nm range against our 360..830 (up to 7e-5 here).
constexpr double kLocusTolerance = 3e-4;

}  // namespace

TEST_CASE("CIE 1931 table: published values of the 2-degree observer", "[blackbody]") {
  STATIC_REQUIRE(cie1931::kSamples == 471);
  // CIE 015:2004 table T.4 (and its 5 nm table): the peak of y-bar, a few landmarks.
  int peak_nm = 0;
  double peak = 0.0;
  for (int nm = cie1931::kFirstNm; nm <= cie1931::kLastNm; ++nm)
    if (cmf_at(nm)[1] > peak) peak = cmf_at(nm)[1], peak_nm = nm;
  CHECK(peak_nm == 555);
  CHECK(peak == 1.0);
  CHECK(cmf_at(600)[0] == Approx(1.0622).margin(1e-7));
  CHECK(cmf_at(445)[2] == Approx(1.7826).margin(1e-7));
  CHECK(cmf_at(380)[0] == Approx(0.001368).margin(1e-9));
  CHECK(cmf_at(380)[1] == Approx(0.000039).margin(1e-9));
  CHECK(cmf_at(380)[2] == Approx(0.006450).margin(2e-9));
  CHECK(cmf_at(500)[0] == Approx(0.0049).margin(1e-7));
  CHECK(cmf_at(500)[1] == Approx(0.3230).margin(1e-7));
  CHECK(cmf_at(500)[2] == Approx(0.2720).margin(1e-7));
  CHECK(cmf_at(700)[0] == Approx(0.011359).margin(1e-6));
  CHECK(cmf_at(700)[1] == Approx(0.004102).margin(1e-7));
  CHECK(cmf_at(700)[2] == 0.0);
  // The integral of y-bar at 1 nm: pbrt-v4's CIE_Y_integral (106.856895), the copy's checksum.
  double y_sum = 0.0;
  for (int nm = cie1931::kFirstNm; nm <= cie1931::kLastNm; ++nm) y_sum += cmf_at(nm)[1];
  CHECK(y_sum == Approx(106.856895).margin(1e-4));
  for (int nm = cie1931::kFirstNm; nm <= cie1931::kLastNm; ++nm) {
    INFO(nm << " nm");
    for (int c = 0; c < 3; ++c) CHECK(cmf_at(nm)[c] >= 0.0);
  }
}

TEST_CASE("Blackbody chromaticity lies on the published Planckian locus", "[blackbody]") {
  using Xyz = std::function<glm::dvec3(double)>;
  const Xyz device = [](double k) { return vr::blackbody_xyz(k); };
  const Xyz reference = [](double k) { return vr::reference::blackbody_xyz(k); };
  for (const auto& [side, xyz_of] : {std::pair{"device", device}, std::pair{"reference", reference}}) {
    for (const LocusPoint& p : kWalkerLocus) {
      INFO(side << " at " << p.kelvin << " K");
      const glm::dvec3 xyz = xyz_of(p.kelvin);
      CHECK(xyz.y == 1.0);
      const double sum = xyz.x + xyz.y + xyz.z;
      CHECK(xyz.x / sum == Approx(p.x).margin(kLocusTolerance));
      CHECK(xyz.y / sum == Approx(p.y).margin(kLocusTolerance));
    }
  }
}

TEST_CASE("Blackbody colours: luminance 1, near white at 6500 K, red when cool, blue when hot", "[blackbody]") {
  for (const auto& range : {glm::vec2(800, 2500), glm::vec2(1000, 12000), glm::vec2(9000, 100)}) {
    const auto table = make_emission_table(media_with("blackbody", range.x, range.y), 256);
    REQUIRE(table.size() == 256);
    for (std::size_t i = 0; i < table.size(); ++i) {
      INFO(range.x << ".." << range.y << " K, entry " << i);
      const glm::vec3 c(table[i]);
      CHECK(table[i].w == 0.0f);
      CHECK(luminance(c) == Approx(1.0).margin(1e-6));
      CHECK(std::min({c.x, c.y, c.z}) >= 0.0f);
    }
  }
  for (const double k : {1000.0, 6500.0, 30000.0}) {
    INFO(k << " K");
    CHECK(luminance(vr::blackbody_rgb(k)) == Approx(1.0).margin(1e-6));
    CHECK(luminance(vr::reference::blackbody_rgb(k)) == Approx(1.0).margin(1e-6));
  }

  // D65 (6504 K, just off the locus) is sRGB's white: the black body at 6500 K is within 5%.
  for (const glm::vec3 white : {vr::blackbody_rgb(6500), vr::reference::blackbody_rgb(6500)}) {
    CHECK(white.x == Approx(1.0).margin(0.05));
    CHECK(white.y == Approx(1.0).margin(0.05));
    CHECK(white.z == Approx(1.0).margin(0.05));
  }
  const glm::vec3 cool = vr::blackbody_rgb(1000), warm = vr::blackbody_rgb(2000), hot = vr::blackbody_rgb(10000);
  CHECK(cool.x > 10.0f * cool.y);
  CHECK(cool.z == 0.0f);  // outside the gamut: clamped
  CHECK(warm.x > warm.y);
  CHECK(warm.y > warm.z);
  CHECK(warm.z > 0.0f);  // inside the gamut from about 1900 K
  CHECK(hot.z > hot.y);
  CHECK(hot.y > hot.x);
  // Hotter is bluer: r/b falls and b/g rises with the temperature all the way.
  double last_rb = INFINITY, last_bg = -INFINITY;
  for (double k = 2000; k <= 20000; k += 250) {
    INFO(k << " K");
    const glm::vec3 c = vr::blackbody_rgb(k);
    CHECK(c.x / c.z < last_rb);
    CHECK(c.z / c.y > last_bg);
    last_rb = c.x / c.z;
    last_bg = c.z / c.y;
  }
}

TEST_CASE("Emission table: the device table against the reference's emission_colour", "[blackbody]") {
  // Per entry and component, |device - reference| <= 1e-3 x the reference colour's largest
  // component (near-zero components are measured against the colour, not themselves). Measured:
  // at most 3.5e-4 for blackbody (the device's derived matrix against the standard's 4-decimal
  // one) and 4.2e-4 for jet (decoded at every 1/255 and interpolated linearly against
  // interpolated and then decoded: jet's steep ramps), 1e-4 for coolwarm, 2.4e-7 for viridis.
  constexpr double kRelative = 1e-3;
  struct Case {
    RenderSettings::Media media;
    int size;
  };
  const Case cases[] = {
      {media_with("blackbody", 800, 2500), 256},  {media_with("blackbody", 1500, 40000), 1024},
      {media_with("blackbody", 7000, 1200), 33}, {media_with("viridis"), 256},
      {media_with("jet"), 1000},                  {media_with("coolwarm"), 77},
  };
  for (const Case& c : cases) {
    const auto table = make_emission_table(c.media, c.size);
    REQUIRE(table.size() == std::size_t(c.size));
    double worst = 0.0;
    for (int i = 0; i < c.size; ++i) {
      const float t = float(double(i) / double(c.size - 1));
      const glm::vec3 ref = reference::emission_colour(c.media, t), dev(table[std::size_t(i)]);
      const double scale = std::max({ref.x, ref.y, ref.z});
      REQUIRE(scale > 0.0);
      const double diff = std::max({std::abs(dev.x - ref.x), std::abs(dev.y - ref.y), std::abs(dev.z - ref.z)});
      worst = std::max(worst, diff / scale);
      INFO(c.media.emission_map << " " << c.media.blackbody_kelvin.x << ".." << c.media.blackbody_kelvin.y
                                << " K, entry " << i << ": device " << dev.x << " " << dev.y << " " << dev.z
                                << ", reference " << ref.x << " " << ref.y << " " << ref.z);
      CHECK(diff <= kRelative * scale);
    }
    INFO(c.media.emission_map << " " << c.media.blackbody_kelvin.x << ".." << c.media.blackbody_kelvin.y
                              << " K, " << c.size << " entries: worst relative difference " << worst);
    CHECK(worst <= kRelative);
  }
  // t outside [0,1] (and NaN) is clamped by the reference.
  const auto m = media_with("blackbody", 1000, 5000);
  CHECK(reference::emission_colour(m, -3.0f) == reference::emission_colour(m, 0.0f));
  CHECK(reference::emission_colour(m, NAN) == reference::emission_colour(m, 0.0f));
  CHECK(reference::emission_colour(m, 7.0f) == reference::emission_colour(m, 1.0f));
  CHECK(reference::emission_colour(m, 1.0f) == reference::blackbody_rgb(5000));
}

TEST_CASE("Emission table: the documented colours", "[blackbody]") {
  // docs/media.md "Emission colours" prints the device's colours (4 decimals);
  // `build/vr_tests "Emission table: the documented colours" -s` shows them as computed.
  struct Row {
    double kelvin;
    glm::vec3 rgb;
  };
  const Row rows[] = {
      {1000, {4.5713f, 0.0393f, 0.0000f}}, {1500, {3.2499f, 0.4322f, 0.0000f}},
      {2000, {2.5205f, 0.6469f, 0.0204f}}, {3000, {1.7710f, 0.8443f, 0.2721f}},
      {6500, {1.0434f, 0.9836f, 1.0350f}},
  };
  for (const Row& row : rows) {
    const glm::vec3 dev = vr::blackbody_rgb(row.kelvin), ref = vr::reference::blackbody_rgb(row.kelvin);
    char line[160];
    std::snprintf(line, sizeof line, "| %.0f K | %.4f | %.4f | %.4f | (reference %.4f %.4f %.4f)", row.kelvin, dev.x,
                  dev.y, dev.z, ref.x, ref.y, ref.z);
    INFO(line);
    // The device's colours as printed (rounded to 4 decimals); the reference's within the
    // comparison's tolerance of the colour's largest component.
    const float largest = std::max({row.rgb.x, row.rgb.y, row.rgb.z});
    for (int c = 0; c < 3; ++c) {
      CHECK(dev[c] == Approx(row.rgb[c]).margin(1e-4));
      CHECK(ref[c] == Approx(row.rgb[c]).margin(1e-3 * largest + 1e-4));
    }
  }
}

TEST_CASE("Emission table: bad maps, sizes and temperatures are input errors", "[blackbody]") {
  const auto bad = media_with("parula");
  CHECK_THROWS_AS(make_emission_table(bad, 256), InputError);
  try {
    make_emission_table(bad, 256);
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Contains("'parula'") && Contains("blackbody"));
    for (const auto name : kColormapNames) CHECK_THAT(message, Contains(std::string(name)));
  }
  CHECK_THROWS_WITH(make_emission_table(media_with("Blackbody"), 16),
                    Contains("expected one of blackbody|jet|viridis|magma|inferno|plasma|turbo|gray|coolwarm"));
  CHECK(emission_map_names(", ") == "blackbody, jet, viridis, magma, inferno, plasma, turbo, gray, coolwarm");
  CHECK_THROWS_WITH(make_emission_table(media_with("bad\nname"), 16), Contains("'bad?name'"));
  try {
    reference::emission_colour(bad, 0.5f);
    FAIL("the reference accepted 'parula'");
  } catch (const InputError& e) {
    const std::string message = e.what();
    CHECK_THAT(message, Contains("'parula'") && Contains("blackbody"));
    for (const auto name : kColormapNames) CHECK_THAT(message, Contains(std::string(name)));
  }

  CHECK_THROWS_AS(make_emission_table(media_with("blackbody"), 1), InputError);
  CHECK_THROWS_AS(make_emission_table(media_with("viridis"), kMaxLutSize + 1), InputError);
  CHECK(make_emission_table(media_with("viridis"), 2).size() == 2);
  for (const float k : {0.0f, -5.0f, -INFINITY, NAN, INFINITY}) {
    INFO(k << " K");
    CHECK_THROWS_AS(make_emission_table(media_with("blackbody", 1000.0f, k), 8), InputError);
    CHECK_THROWS_AS(vr::blackbody_xyz(k), InputError);
    CHECK_THROWS_AS(vr::reference::blackbody_xyz(k), InputError);
    CHECK_THROWS_AS(reference::emission_colour(media_with("blackbody", k, 2000.0f), 0.0f), InputError);
  }
  // A preset ignores the temperatures.
  CHECK_NOTHROW(make_emission_table(media_with("magma", 0.0f, NAN), 8));
}

TEST_CASE("Blackbody: any positive temperature, however cool or hot", "[blackbody]") {
  // As K -> 0 the spectrum (within 360..830 nm) concentrates at 830 nm: its chromaticity, from
  // the table. Nothing overflows or underflows into NaN on the way, down to float's least value.
  const double* red_end = cmf_at(cie1931::kLastNm);
  const double red_x = red_end[0] / (red_end[0] + red_end[1] + red_end[2]);
  const double red_y = red_end[1] / (red_end[0] + red_end[1] + red_end[2]);
  for (const double k : {1e-45, 1e-3, 1.0, 10.0, 100.0, 1e5, 1e9}) {
    for (const glm::dvec3 xyz : {vr::blackbody_xyz(k), vr::reference::blackbody_xyz(k)}) {
      INFO(k << " K: " << xyz.x << " " << xyz.y << " " << xyz.z);
      REQUIRE(std::isfinite(xyz.x + xyz.y + xyz.z));
      if (k <= 10.0) {
        const double sum = xyz.x + xyz.y + xyz.z;
        CHECK(xyz.x / sum == Approx(red_x).margin(1e-4));
        CHECK(xyz.y / sum == Approx(red_y).margin(1e-4));
      }
    }
    const glm::vec3 dev = vr::blackbody_rgb(k), ref = vr::reference::blackbody_rgb(k);
    INFO(k << " K: device " << dev.x << " " << dev.y << " " << dev.z << ", reference " << ref.x << " " << ref.y << " "
           << ref.z);
    CHECK(luminance(dev) == Approx(1.0).margin(1e-6));
    CHECK(luminance(ref) == Approx(1.0).margin(1e-6));
    const float largest = std::max({ref.x, ref.y, ref.z});
    for (int c = 0; c < 3; ++c) CHECK(dev[c] == Approx(ref[c]).margin(1e-3 * largest));
  }
  // A cool body is pure red after the gamut rule: r = 1 / 0.2126.
  CHECK(vr::blackbody_rgb(100.0).x == Approx(1.0 / 0.2126).epsilon(1e-6));
  CHECK(vr::blackbody_rgb(100.0).y == 0.0f);
}
