// Gradient preprocessing: the reference against analytic truth and the boundary rule, then the
// device kernel and its max-norm reduction against the reference, and gradients computed on the
// fly against stored ones.
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "compare.h"
#include "device_fixture.h"
#include "reference/gradient.h"
#include "image/compare.h"
#include "render/device_volume.h"
#include "render/renderer.h"
#include "scene/transfer_function.h"
#include "volume/load.h"
#include "volume/procedural.h"

using namespace vr;

namespace {

// A linear field on an odd, non-cubic, anisotropic grid.
Volume linear_volume(glm::ivec3 dims, glm::vec3 spacing, glm::vec3 a, float b) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.origin = glm::vec3(0.25f, -0.5f, 1.0f);
  v.density.resize(v.voxel_count());
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) v.density[v.index(i, j, k)] = glm::dot(a, glm::vec3(i, j, k) * spacing) + b;
  return v;
}

Volume random_volume(glm::ivec3 dims, glm::vec3 spacing, unsigned seed) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.density.resize(v.voxel_count());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (auto& d : v.density) d = u(rng);
  return v;
}

// sin(2x) cos(3y) exp(z): smooth, so central differences converge at second order.
struct SmoothField final : AnalyticField {
  float value(glm::dvec3 p) const override { return float(std::sin(2 * p.x) * std::cos(3 * p.y) * std::exp(p.z)); }
  glm::dvec3 gradient(glm::dvec3 p) const override {
    return {2 * std::cos(2 * p.x) * std::cos(3 * p.y) * std::exp(p.z), -3 * std::sin(2 * p.x) * std::sin(3 * p.y) * std::exp(p.z),
            std::sin(2 * p.x) * std::cos(3 * p.y) * std::exp(p.z)};
  }
};

double interior_max_error(int n) {
  const SmoothField f;
  const Volume v = sample_field(f, n, "smooth");
  const auto g = reference::central_difference_gradient(v);
  double err = 0;
  for (int k = 1; k < n - 1; ++k)
    for (int j = 1; j < n - 1; ++j)
      for (int i = 1; i < n - 1; ++i) {
        const glm::dvec3 truth = f.gradient(glm::dvec3(v.position(i, j, k)));
        err = std::fmax(err, glm::length(glm::dvec3(glm::vec3(g[v.index(i, j, k)])) - truth));
      }
  return err;
}

void check_device_matches_reference(const Volume& v) {
  const auto& ctx = test::device_context();
  const auto ref = reference::central_difference_gradient(v);
  const float ref_max = reference::max_gradient_norm(ref);
  const DeviceVolume dv(ctx, v);
  const auto dev = dv.download_gradient_density();
  const float* ref_flat = &ref[0].x;
  // Same float expression on both sides; OpenCL allows 2.5 ulp for division, hence 1e-5 relative.
  const double abs_tol = 1e-6 * std::fmax(1.0, double(ref_max));
  static const char* const channels[4] = {"gx", "gy", "gz", "density"};
  const auto m = test::compare_arrays(ref_flat, dev.data(), dev.size(), abs_tol, 1e-5, 4, channels);
  INFO("volume " << v.source.name << " " << v.dims.x << "x" << v.dims.y << "x" << v.dims.z << ": " << m.count
                 << " mismatches, max abs " << m.max_abs << "\n" << m.report);
  CHECK(m.count == 0);
  INFO("max norm: reference " << ref_max << ", device " << dv.max_gradient_norm());
  CHECK(std::fabs(dv.max_gradient_norm() - ref_max) <= 1e-5 * std::fmax(ref_max, 1e-30f));
}

}  // namespace

TEST_CASE("reference gradient is exact on linear fields, boundary included", "[gradient]") {
  const glm::vec3 a(0.7f, -1.3f, 2.1f);
  const Volume v = linear_volume({37, 53, 29}, {0.01f, 0.02f, 0.015f}, a, 0.5f);
  const auto g = reference::central_difference_gradient(v);
  for (size_t i = 0; i < g.size(); ++i) {
    REQUIRE(g[i].x == Approx(a.x).epsilon(1e-3));
    REQUIRE(g[i].y == Approx(a.y).epsilon(1e-3));
    REQUIRE(g[i].z == Approx(a.z).epsilon(1e-3));
    REQUIRE(g[i].w == v.density[i]);
  }
}

TEST_CASE("reference gradient converges at second order in the interior", "[gradient]") {
  const double e32 = interior_max_error(17), e64 = interior_max_error(33);
  INFO("max interior error: N=17 " << e32 << ", N=33 " << e64);
  // Halving h divides a second-order error by 4; allow for the higher-order terms.
  CHECK(e32 / e64 > 3.5);
  CHECK(e32 / e64 < 4.5);
}

TEST_CASE("boundary voxels copy the gradient of the clamped interior index", "[gradient]") {
  const Volume v = random_volume({7, 5, 6}, {0.1f, 0.2f, 0.3f}, 42u);
  const auto g = reference::central_difference_gradient(v);
  const glm::ivec3 n = v.dims;
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const int ci = std::clamp(i, 1, n.x - 2), cj = std::clamp(j, 1, n.y - 2), ck = std::clamp(k, 1, n.z - 2);
        const glm::vec3 want((v.at(ci + 1, cj, ck) - v.at(ci - 1, cj, ck)) / (2 * 0.1f),
                             (v.at(ci, cj + 1, ck) - v.at(ci, cj - 1, ck)) / (2 * 0.2f),
                             (v.at(ci, cj, ck + 1) - v.at(ci, cj, ck - 1)) / (2 * 0.3f));
        const glm::vec4 got = g[v.index(i, j, k)];
        INFO("voxel " << i << "," << j << "," << k);
        REQUIRE(got.x == want.x);
        REQUIRE(got.y == want.y);
        REQUIRE(got.z == want.z);
        // The whole vector of the inner neighbour, not only the normal component.
        REQUIRE(glm::vec3(got) == glm::vec3(g[v.index(ci, cj, ck)]));
      }
}

TEST_CASE("axes with fewer than 3 voxels have zero gradient along them", "[gradient]") {
  const Volume v = random_volume({2, 6, 1}, {1.0f, 1.0f, 1.0f}, 7u);
  const auto g = reference::central_difference_gradient(v);
  for (const auto& x : g) {
    REQUIRE(x.x == 0.0f);
    REQUIRE(x.z == 0.0f);
  }
  REQUIRE(reference::max_gradient_norm(g) > 0.0f);
}

TEST_CASE("device gradient matches the reference", "[device][gradient]") {
  SECTION("linear, odd non-cubic dims, anisotropic spacing") {
    Volume v = linear_volume({37, 53, 29}, {0.01f, 0.02f, 0.015f}, {0.7f, -1.3f, 2.1f}, 0.5f);
    v.source.name = "linear";
    check_device_matches_reference(v);
  }
  SECTION("random field, anisotropic") {
    Volume v = random_volume({19, 8, 23}, {0.05f, 0.01f, 0.02f}, 3u);
    v.source.name = "random";
    check_device_matches_reference(v);
  }
  SECTION("degenerate axes") {
    Volume v = random_volume({2, 9, 1}, {0.5f, 0.25f, 1.0f}, 5u);
    v.source.name = "degenerate";
    check_device_matches_reference(v);
  }
  SECTION("marschner-lobb") { check_device_matches_reference(make_procedural("marschner-lobb:41", 1)); }
  SECTION("plume") { check_device_matches_reference(make_procedural("plume:64", 1)); }
  SECTION("real volume: carotid (.bin)") {
    check_device_matches_reference(load_volume_file(VOLRENDER_SOURCE_DIR "/data/derived/carotid_76x49x45.a5.bin", {}));
  }
}

TEST_CASE("automatic gradient storage stores when it fits the device", "[gradient]") {
  cl::DeviceInfo d;
  d.global_mem = 8ull << 30;
  d.max_alloc = 2ull << 30;
  const size_t v256 = size_t(256) * 256 * 256, v512 = size_t(512) * 512 * 512;
  CHECK(resolve_gradient_storage(GradientStorage::automatic, d, v256) == GradientStorage::stored);
  // 512^3: the packed buffer (2 GiB) fits one allocation, but with the density 2.5 GiB of 8 is
  // under half the memory: stored. On a 4 GiB device it is not.
  CHECK(resolve_gradient_storage(GradientStorage::automatic, d, v512) == GradientStorage::stored);
  d.global_mem = 4ull << 30;
  CHECK(resolve_gradient_storage(GradientStorage::automatic, d, v512) == GradientStorage::on_the_fly);
  d.global_mem = 64ull << 30;
  d.max_alloc = 1ull << 30;  // the packed buffer exceeds the largest allocation
  CHECK(resolve_gradient_storage(GradientStorage::automatic, d, v512) == GradientStorage::on_the_fly);
  CHECK(resolve_gradient_storage(GradientStorage::stored, d, v512) == GradientStorage::stored);
  CHECK(resolve_gradient_storage(GradientStorage::on_the_fly, d, v256) == GradientStorage::on_the_fly);
}

TEST_CASE("gradients computed on the fly match stored gradients", "[device][gradient]") {
  const auto& ctx = test::device_context();
  std::vector<Volume> volumes;
  volumes.push_back(random_volume({7, 5, 6}, {0.1f, 0.2f, 0.3f}, 11u));  // mostly border cells
  volumes.push_back(random_volume({19, 8, 23}, {0.05f, 0.01f, 0.02f}, 3u));
  volumes.push_back(random_volume({2, 9, 1}, {0.5f, 0.25f, 1.0f}, 5u));  // axes with no gradient
  volumes.push_back(make_procedural("plume:48", 1));
  const auto tf = std::make_shared<TransferFunction>(
      make_preset_transfer_function("viridis", std::string_view("0:0,0.3:0.1,1:0.6")));
  for (const Volume& v : volumes) {
    const DeviceVolume stored(ctx, v, GradientStorage::stored, DensityFetch::buffer),
        fly(ctx, v, GradientStorage::on_the_fly, DensityFetch::buffer);
    INFO("volume " << v.dims.x << "x" << v.dims.y << "x" << v.dims.z);
    REQUIRE(fly.gradient_storage() == GradientStorage::on_the_fly);
    CHECK(fly.device_bytes() == v.voxel_count() * sizeof(float));
    CHECK(stored.device_bytes() == v.voxel_count() * 5 * sizeof(float));
    CHECK_THROWS_AS(fly.gradient_density(), std::logic_error);
    // The same stencil over the same floats: the max norm is the same number.
    CHECK(fly.max_gradient_norm() == stored.max_gradient_norm());
    for (int mode = 0; mode < 6; ++mode) {
      RenderSettings s;
      s.width = 40;
      s.height = 32;
      s.interp = mode % 2 ? Interp::nearest : Interp::trilinear;
      if (mode >= 2) {
        s.classifier = Classifier::tf;
        s.tf = tf;
        s.gradient_opacity = true;
      }
      if (mode >= 4) {
        s.blend = Blend::isosurface;
        s.iso_value = 0.5f;
      }
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      DeviceRenderer r(ctx);
      const Image a = r.render(stored, s, cam), b = r.render(fly, s, cam);
      double diff = 0;
      for (size_t i = 0; i < a.pixels.size(); ++i)
        for (int c = 0; c < 4; ++c) diff = std::fmax(diff, std::fabs(double(a.pixels[i][c]) - double(b.pixels[i][c])));
      INFO("mode " << mode << ": max difference " << diff);
      float max_alpha = 0;
      for (const auto& px : b.pixels) max_alpha = std::fmax(max_alpha, px.w);
      if (mode >= 2) CHECK(max_alpha > 0.01f);  // the TF modes render something (the report classifier stays faint on these)
      // And against the scalar reference directly, with the renderer's tolerances.
      const ImageDiff ref = compare_images(test::render_reference(v, s, cam), b);
      INFO("on the fly vs reference: max " << ref.max_abs_error << ", frac > 1/255 " << ref.frac_over_1_255);
      if (s.interp == Interp::nearest) {
        CHECK(ref.frac_over_1_255 <= kNearestMaxFracOver);
        CHECK(ref.mean_abs_error <= kNearestMaxMean);
      } else {
        CHECK(ref.max_abs_error <= 1e-4);
      }
      // Nearest reads one voxel's gradient with the stored path's operations: the same bits.
      // Trilinear interpolates differences before dividing by 2h: rounding only.
      if (s.interp == Interp::nearest) {
        CHECK(diff == 0.0);
      } else {
        CHECK(diff <= 2e-6);
      }
    }
  }
}
