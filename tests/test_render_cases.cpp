// Render cases the device-vs-reference suite lacked (issue 12, part 6): anisotropic spacing with a
// non-zero origin in both world modes, 1- and 2-voxel axes, closed forms computed here from the
// formulas (Beer-Lambert shadow through a constant slab, MIP/MinIP/average of a linear ramp),
// backward compositing ignoring the early-termination threshold, and a distant camera. Images
// are compared raw: premultiplied colour and alpha, unclamped.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "device_fixture.h"
#include "reference/gradient.h"
#include "reference/raymarch.h"
#include "render/device_volume.h"
#include "render/lut.h"
#include "render/params.h"
#include "scene/transfer_function.h"
#include "volume/procedural.h"

using namespace vr;

namespace {

Image ref(const Volume& v, const RenderSettings& s, const Camera& c) { return test::render_reference(v, s, c); }
Image dev(const Volume& v, const RenderSettings& s, const Camera& c) {
  return test::render_device(test::device_context(), v, s, c);
}

struct RawDiff {
  double max_abs = 0, mean_abs = 0, frac_over_1_255 = 0;
};

// Every channel of every pixel, colour and alpha, as the kernel wrote them.
RawDiff raw_diff(const Image& a, const Image& b) {
  REQUIRE(a.pixels.size() == b.pixels.size());
  RawDiff d;
  size_t over = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    double m = 0;
    for (int c = 0; c < 4; ++c) {
      const double e = std::fabs(double(a.pixels[i][c]) - double(b.pixels[i][c]));
      m = std::isnan(e) ? INFINITY : std::max(m, e);
    }
    d.max_abs = std::max(d.max_abs, m);
    d.mean_abs += m;
    over += m > 1.0 / 255.0;
  }
  d.mean_abs /= double(a.pixels.size());
  d.frac_over_1_255 = double(over) / double(a.pixels.size());
  return d;
}

// Sum of every channel: the report classifier's opacities are tiny (often clamped to 0), its
// colours are not, so "the image is not empty" looks at both.
double total(const Image& img) {
  double t = 0;
  for (const auto& p : img.pixels) t += double(p.x) + double(p.y) + double(p.z) + double(p.w);
  return t;
}

bool same_bytes(const Image& a, const Image& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)) == 0;
}

Volume with_grid(Volume v, glm::dvec3 spacing, glm::dvec3 origin, WorldUnits world) {
  v.source.file_spacing = spacing;
  v.source.file_origin = origin;
  place_in_world(v, world);
  return v;
}

// Steps scaled to the box, so a physical-unit volume gets as many samples as a normalised one.
void scale_steps(RenderSettings& s, const Volume& v) {
  const float longest = std::max({v.box_size().x, v.box_size().y, v.box_size().z});
  s.dt = 0.02f * longest;
  s.shadow_dt = 0.07f * longest;
  s.light_offset = glm::vec3(5.0f, 1.0f, 0.0f) * longest;
  s.kappa = 5.0f / longest;
  s.opacity_unit_distance = 0.02f * longest;
}

}  // namespace

TEST_CASE("device matches reference on anisotropic spacing with a non-zero origin, both world modes", "[device][render][aniso]") {
  // Spacing differs per axis in the file, and the origin is far from 0: normalised keeps the
  // aspect (and so the anisotropy), physical keeps both.
  const Volume base = make_procedural("marschner-lobb:20", 1);
  const auto tf = std::make_shared<TransferFunction>(
      make_preset_transfer_function("viridis", std::string_view("0:0,0.3:0.05,0.7:0.6,1:0.9")));
  for (WorldUnits world : {WorldUnits::normalized, WorldUnits::physical}) {
    const Volume v = with_grid(base, {0.55, 1.3, 0.8}, {3.0, -2.0, 1.5}, world);
    if (world == WorldUnits::physical) REQUIRE(v.origin == glm::vec3(3.0f, -2.0f, 1.5f));
    for (int mode = 0; mode < 7; ++mode) {
      RenderSettings s = test::buffer_fetch_settings();
      s.width = 40;
      s.height = 32;
      scale_steps(s, v);
      s.camera.azimuth = 35.0f;
      s.camera.elevation = 20.0f;
      s.interp = mode == 2 ? Interp::nearest : Interp::trilinear;
      s.composite = mode == 1 ? Composite::backward : Composite::forward;
      s.shadows = mode == 1 || mode == 4 ? Shadows::rays : mode == 3 ? Shadows::volume : Shadows::none;
      s.gradients = mode == 5 ? GradientStorage::on_the_fly : GradientStorage::stored;
      if (mode >= 4) {
        s.classifier = Classifier::tf;
        s.tf = tf;
      }
      if (mode == 6) s.clips = {{1, v.box_min().y + 0.3f * v.box_size().y, v.box_max().y}};
      s.early_termination = 1.0f;
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      const Image r = ref(v, s, cam), d = dev(v, s, cam);
      const RawDiff e = raw_diff(r, d);
      INFO((world == WorldUnits::physical ? "physical" : "normalized")
           << " mode " << mode << ": max " << e.max_abs << " mean " << e.mean_abs << " frac>1/255 " << e.frac_over_1_255);
      REQUIRE(total(r) > 5.0);  // the view is not empty
      if (s.interp == Interp::nearest) {
        CHECK(e.frac_over_1_255 <= 0.005);
        CHECK(e.mean_abs <= 1e-3);
      } else {
        CHECK(e.max_abs <= 1e-4);
      }
    }
  }
}

TEST_CASE("volumes with 1- and 2-voxel axes render the same on both backends", "[device][render][thin]") {
  const glm::ivec3 shapes[] = {{9, 7, 1}, {1, 7, 9}, {9, 2, 7}, {2, 2, 2}, {2, 1, 8}, {1, 2, 6}};
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.05f, 1.0f);
  for (const glm::ivec3 n : shapes)
    for (Interp interp : {Interp::trilinear, Interp::nearest}) {
      Volume v;
      v.dims = n;
      v.density.resize(v.voxel_count());
      for (float& d : v.density) d = u(rng);
      v.source.file_spacing = glm::dvec3(1.0);
      place_in_world(v, WorldUnits::normalized);
      RenderSettings s = test::buffer_fetch_settings();
      s.width = s.height = 24;
      s.interp = interp;
      s.camera.azimuth = 40.0f;
      s.camera.elevation = 25.0f;
      s.shadows = Shadows::rays;
      s.gain = 40.0f;  // few samples cross a thin box: make them show
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      const Image r = ref(v, s, cam), d = dev(v, s, cam);
      const RawDiff e = raw_diff(r, d);
      INFO("dims " << n.x << "x" << n.y << "x" << n.z << (interp == Interp::nearest ? " nearest" : " trilinear") << ": max "
                   << e.max_abs << " frac>1/255 " << e.frac_over_1_255);
      CHECK(total(r) > 0.0);  // a flat box is still hit by the rays that cross it
      if (interp == Interp::nearest)
        CHECK(e.frac_over_1_255 <= 0.005);
      else
        CHECK(e.max_abs <= 1e-4);
    }
}

TEST_CASE("Beer-Lambert shadow through a constant slab equals its closed form on both backends", "[device][render][shadow]") {
  // Constant density rho everywhere in a 9x6x5 box: every shadow sample reads rho exactly, so
  // T = exp(-kappa rho h N), N = floor(min(exit distance, light distance) / h) samples.
  Volume v;
  v.dims = {9, 6, 5};
  const float rho = 0.6f;
  v.density.assign(v.voxel_count(), rho);
  v.source.file_spacing = {1.0, 1.4, 0.9};
  place_in_world(v, WorldUnits::normalized);
  const glm::vec3 lo = v.box_min(), hi = v.box_max();
  RenderSettings s;
  s.shadow_dt = 0.0625f;
  s.kappa = 3.0f;
  const std::vector<glm::vec4> gd = reference::central_difference_gradient(v);
  reference::SampledVolume sampled{v, gd, 0.0f};
  DeviceVolume device(test::device_context(), v, GradientStorage::stored, DensityFetch::buffer);
  std::vector<glm::vec3> pts;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.05f, 0.95f);
  for (int i = 0; i < 64; ++i) pts.push_back(lo + glm::vec3(u(rng), u(rng), u(rng)) * (hi - lo));
  const glm::vec3 lights[] = {glm::vec3(30.0f, 0.3f, 0.2f), glm::vec3(0.2f, 0.3f, -25.0f), glm::vec3(-8.0f, 9.0f, 7.0f),
                              0.5f * (lo + hi) + glm::vec3(0.05f, 0.0f, 0.0f)};
  const cl::Program program(test::device_context(), vr::test::test_entry_files());
  for (const glm::vec3& light : lights) {
    s.light_position = light;
    std::vector<float> want;
    for (const glm::vec3& p : pts) {
      // The distance to the box's exit along L, by the slab formula in closed form.
      const float dist = glm::length(light - p);
      const glm::vec3 L = (light - p) / dist;
      float exit = INFINITY;
      for (int a = 0; a < 3; ++a)
        if (L[a] != 0.0f) exit = std::min(exit, ((L[a] > 0 ? hi[a] : lo[a]) - p[a]) / L[a]);
      const double n = std::floor(double(std::min(exit, dist)) / double(s.shadow_dt));
      want.push_back(float(std::exp(-double(s.kappa) * rho * double(s.shadow_dt) * n)));
    }
    const Camera cam = make_camera(s.camera, v, 8, 8);
    const gpu::RenderParams params = make_render_params(s, cam, device.desc());
    const auto& ctx = test::device_context();
    cl::Buffer pb(ctx, sizeof(params)), points(ctx, pts.size() * sizeof(glm::vec4)), out(ctx, pts.size() * sizeof(glm::vec2));
    pb.write(ctx, &params, sizeof(params));
    std::vector<glm::vec4> p4;
    for (const auto& p : pts) p4.emplace_back(p, 0.0f);
    points.write(ctx, p4.data(), p4.size() * sizeof(glm::vec4));
    cl::Kernel k(program, "stage_shadow");
    k.set_arg(0, device.density());
    k.set_arg(1, pb);
    k.set_arg(2, points);
    k.set_arg(3, out);
    const size_t n = pts.size();
    k.launch(ctx, 1, &n, nullptr);
    std::vector<glm::vec2> got(n);
    out.read(ctx, got.data(), n * sizeof(glm::vec2));
    double darkest = 1.0;
    for (size_t i = 0; i < n; ++i) {
      INFO("light (" << light.x << ", " << light.y << ", " << light.z << ") point " << i);
      CHECK(got[i].x == Approx(want[i]).epsilon(1e-5).margin(1e-7));
      CHECK(reference::shadow_transmittance(sampled, s, pts[i], light) == Approx(want[i]).epsilon(1e-5).margin(1e-7));
      darkest = std::min(darkest, double(want[i]));
    }
    CHECK(darkest < 0.9);  // the slab does cast a shadow
  }
}

TEST_CASE("MIP, MinIP and average of a linear ramp along the rays equal their closed forms", "[device][render][mip]") {
  // Density z / Lz, viewed orthographically along +z: every ray samples z_k = k dt, k = 0..K,
  // K = floor(1/dt), so MIP = K dt, MinIP = 0 and average = K dt / 2; the report classifier
  // shows the value v as jet(v) (docs/conventions.md's formula, written out here) with alpha 1.
  Volume v;
  v.dims = {6, 6, 33};
  v.density.resize(v.voxel_count());
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) v.density[v.index(i, j, k)] = float(k) / float(v.dims.z - 1);
  v.source.file_spacing = glm::dvec3(1.0);
  place_in_world(v, WorldUnits::normalized);  // z is the longest side: [0, 1]
  auto jet = [](double x) {
    auto ch = [&](double c) { return std::clamp(1.5 - std::fabs(4.0 * x - c), 0.0, 1.0); };
    return glm::dvec3(ch(3.0), ch(2.0), ch(1.0));
  };
  RenderSettings s = test::buffer_fetch_settings();
  s.width = s.height = 16;
  s.dt = 0.03f;
  s.camera.projection = Projection::orthographic;
  s.camera.ortho_height = 0.1f;  // every ray crosses the box's full depth
  const double K = std::floor(1.0 / double(s.dt));
  const std::pair<Blend, double> cases[] = {
      {Blend::mip, K * s.dt}, {Blend::minip, 0.0}, {Blend::average, K * s.dt / 2.0}};
  for (const auto& [blend, value] : cases)
    for (Interp interp : {Interp::trilinear, Interp::nearest}) {
      s.blend = blend;
      s.interp = interp;
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      // Nearest reads the closest voxel: a sample at z takes round(z 32) / 32.
      double want_value = value;
      if (interp == Interp::nearest) {
        double acc = blend == Blend::mip ? -1.0 : blend == Blend::minip ? 2.0 : 0.0;
        for (int k = 0; k <= int(K); ++k) {
          const double q = std::floor(k * double(s.dt) * 32.0 + 0.5) / 32.0;
          acc = blend == Blend::mip ? std::max(acc, q) : blend == Blend::minip ? std::min(acc, q) : acc + q;
        }
        want_value = blend == Blend::average ? acc / (K + 1.0) : acc;
      }
      const glm::dvec3 want = jet(want_value);
      for (const Image& img : {ref(v, s, cam), dev(v, s, cam)})
        for (const auto& p : img.pixels) {
          INFO("blend " << int(blend) << (interp == Interp::nearest ? " nearest" : " trilinear") << ": value "
                        << want_value);
          REQUIRE(p.w == 1.0f);
          REQUIRE(p.x == Approx(want.x).margin(2e-5));
          REQUIRE(p.y == Approx(want.y).margin(2e-5));
          REQUIRE(p.z == Approx(want.z).margin(2e-5));
        }
    }
}

TEST_CASE("backward compositing ignores the early-termination threshold; forward obeys it", "[device][render][composite]") {
  const Volume v = make_procedural("plume:24", 1);
  RenderSettings s = test::buffer_fetch_settings();
  s.width = s.height = 32;
  // A TF opaque enough that many rays pass the threshold (the report's opacities stay tiny).
  s.classifier = Classifier::tf;
  s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("gray", std::string_view("0:0,0.1:0.4,1:1")));
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  for (Shadows sh : {Shadows::none, Shadows::rays}) {
    s.shadows = sh;
    s.composite = Composite::backward;
    s.early_termination = 1.0f;
    const Image dev_full = dev(v, s, cam), ref_full = ref(v, s, cam);
    s.early_termination = 0.3f;
    CHECK(same_bytes(dev(v, s, cam), dev_full));
    CHECK(same_bytes(ref(v, s, cam), ref_full));
    // Forward does stop at 0.3, so the threshold is in effect and the rays do pass it.
    s.composite = Composite::forward;
    const Image fwd_cut = dev(v, s, cam);
    s.early_termination = 1.0f;
    CHECK(raw_diff(fwd_cut, dev(v, s, cam)).max_abs > 1e-3);
  }
}

TEST_CASE("a distant camera with a narrow field of view renders the same on both backends", "[device][render][precision]") {
  // At distance 2000 the ray parameters are ~2000, where a float's step is 1.2e-4 (about 1/40
  // of dt): positions lose precision on both backends alike, and the image must still agree.
  const Volume v = make_procedural("marschner-lobb:20", 1);
  RenderSettings s = test::buffer_fetch_settings();
  s.width = 32;
  s.height = 24;
  s.shadows = Shadows::rays;
  s.camera.position = glm::vec3(0.5f, 0.6f, -2000.0f);
  s.camera.look_at = glm::vec3(0.5f, 0.5f, 0.5f);
  s.camera.fov_degrees = 0.04f;  // the box fills the view, as from distance 2 with fov 40
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  const Image r = ref(v, s, cam), d = dev(v, s, cam);
  const RawDiff e = raw_diff(r, d);
  INFO("distant camera: max " << e.max_abs << " mean " << e.mean_abs << " frac>1/255 " << e.frac_over_1_255);
  REQUIRE(total(r) > 20.0);
  CHECK(e.frac_over_1_255 <= 0.005);
  CHECK(e.mean_abs <= 2e-4);
}
