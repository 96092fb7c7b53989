// The volume model: world placement, storage order, size checks, the .bin loader.
#include <catch2/catch.hpp>

#include "util/error.h"
#include "volume/load.h"
#include "volume/procedural.h"

using namespace vr;

TEST_CASE("normalized world units: longest side 1, minimum corner at the origin", "[volume]") {
  Volume v;
  v.dims = {11, 21, 5};
  v.source.file_spacing = {2.0, 1.0, 4.0};
  v.source.file_origin = {100, 80, 1};
  place_in_world(v, WorldUnits::normalized);
  // extents 20, 20, 16 -> scale 1/20
  CHECK(v.box_size().x == Approx(1.0f));
  CHECK(v.box_size().y == Approx(1.0f));
  CHECK(v.box_size().z == Approx(0.8f));
  CHECK(v.origin == glm::vec3(0.0f));
  CHECK(v.spacing.z / v.spacing.x == Approx(2.0f));  // anisotropy kept
  place_in_world(v, WorldUnits::physical);
  CHECK(v.spacing == glm::vec3(2, 1, 4));
  CHECK(v.origin == glm::vec3(100, 80, 1));
  CHECK(v.box_max() == glm::vec3(120, 100, 17));
}

TEST_CASE("storage is x-fastest", "[volume]") {
  Volume v;
  v.dims = {3, 4, 5};
  CHECK(v.index(1, 0, 0) == 1);
  CHECK(v.index(0, 1, 0) == 3);
  CHECK(v.index(0, 0, 1) == 12);
  CHECK(v.index(2, 3, 4) == 59);
}

TEST_CASE("voxel counts are checked before allocating", "[volume]") {
  VolumeLimits lim;
  CHECK(checked_voxel_count("x", 2, 3, 4, lim) == 24);
  CHECK_THROWS_AS(checked_voxel_count("x", 0, 3, 4, lim), InputError);
  CHECK_THROWS_AS(checked_voxel_count("x", -2, 3, 4, lim), InputError);
  CHECK_THROWS_AS(checked_voxel_count("x", 65536, 65536, 65536, lim), InputError);
  lim.max_voxels = 23;
  CHECK_THROWS_WITH(checked_voxel_count("f.bin", 2, 3, 4, lim), Catch::Contains("exceeds the limit"));
}

TEST_CASE("the report's .bin files load with dims, spacing and range", "[volume][data]") {
  const Volume v = load_volume_file(VOLRENDER_SOURCE_DIR "/data/derived/carotid_76x49x45.a5.bin", {});
  CHECK(v.dims == glm::ivec3(76, 49, 45));
  CHECK(v.source.file_spacing.x == Approx(1.0 / 75.0));
  CHECK(v.source.file_spacing.z == Approx(1.0 / 75.0));
  CHECK(v.source.raw_min >= 0.0);
  CHECK(v.source.raw_max == Approx(1.0));
  CHECK(v.box_size().x == Approx(1.0f));
  const Volume b = load_volume_file(VOLRENDER_SOURCE_DIR "/data/derived/bucky_32x32x32.a5.bin", {});
  CHECK(b.dims == glm::ivec3(32));
}

TEST_CASE("procedural volumes are deterministic and sized as asked", "[volume]") {
  const Volume a = make_procedural("plume:32", 7), b = make_procedural("plume:32", 7), c = make_procedural("plume:32", 8);
  CHECK(a.dims == glm::ivec3(16, 32, 16));
  CHECK(a.density == b.density);
  CHECK(a.density != c.density);
  const glm::vec2 r = value_range(a.density);
  CHECK(r.x >= 0.0f);
  CHECK(r.y <= 1.0f);
  CHECK(r.y > 0.3f);
  CHECK(make_procedural("sphere", 1).dims == glm::ivec3(64));
  CHECK(make_procedural("plume", 1).dims == glm::ivec3(64, 128, 64));
  CHECK_THROWS_AS(make_procedural("cube", 1), InputError);
  CHECK_THROWS_AS(make_procedural("sphere:1", 1), InputError);
  CHECK_THROWS_AS(make_procedural("sphere:x", 1), InputError);
}

TEST_CASE("the plume rises from a small emitter, widening and thinning", "[volume]") {
  const Volume v = make_procedural("plume:64", 1);
  REQUIRE(v.dims == glm::ivec3(32, 64, 32));
  // Per height: the area the smoke covers and its mean density there.
  auto row = [&](int j) {
    int covered = 0;
    double sum = 0;
    for (int k = 0; k < v.dims.z; ++k)
      for (int i = 0; i < v.dims.x; ++i)
        if (const float d = v.at(i, j, k); d > 0.01f) {
          ++covered;
          sum += d;
        }
    return std::pair<int, double>(covered, covered ? sum / covered : 0.0);
  };
  const auto low = row(4), mid = row(28), high = row(46);
  CHECK(low.first > 0);
  CHECK(low.first < 48);  // a small emitter: under 5% of the 32x32 row
  CHECK(mid.first > 2 * low.first);
  CHECK(high.first > mid.first);
  CHECK(low.second > mid.second);
  CHECK(mid.second > high.second);
  CHECK(row(63).first == 0);  // faded out before the top
}

TEST_CASE("analytic gradients match finite differences of the fields", "[volume]") {
  const LinearField lin;
  const SphereField sph;
  const MarschnerLobbField ml;
  const AnalyticField* fields[3] = {&lin, &sph, &ml};
  const glm::dvec3 p(0.31, 0.62, 0.47);
  const double h = 1e-4;
  for (const auto* f : fields) {
    const glm::dvec3 g = f->gradient(p);
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 e(0.0);
      e[a] = h;
      const double fd = (double(f->value(p + e)) - double(f->value(p - e))) / (2 * h);
      CHECK(fd == Approx(g[a]).margin(2e-3 * std::max(1.0, std::fabs(g[a]))));
    }
  }
}
