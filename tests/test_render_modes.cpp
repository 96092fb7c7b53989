// Transfer functions, opacity correction, blend modes, jitter, projections, orbit cameras and
// clipping: device against reference for each, plus analytic and property checks.
#include <algorithm>
#include <cmath>
#include <memory>

#include <catch2/catch.hpp>

#include "device_fixture.h"
#include "image/compare.h"
#include "reference/gradient.h"
#include "reference/raymarch.h"
#include "volume/load.h"
#include "volume/procedural.h"

using namespace vr;

namespace {

RenderSettings tf_settings(int w, int h, const char* colormap = "viridis", const char* opacity = "0:0,0.3:0.05,1:0.6") {
  RenderSettings s = test::buffer_fetch_settings();
  s.width = w;
  s.height = h;
  s.classifier = Classifier::tf;
  s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function(colormap, std::string_view(opacity)));
  return s;
}

// A TF mapping density v to grey v (linear) with opacity 1: projections then show the value.
std::shared_ptr<TransferFunction> identity_tf() {
  auto tf = std::make_shared<TransferFunction>();
  tf->colors = {{0.0f, glm::vec3(0.0f)}, {1.0f, glm::vec3(1.0f)}};
  tf->opacity = {{0.0f, 1.0f}, {1.0f, 1.0f}};
  return tf;
}

bool same_image(const Image& a, const Image& b) { return a.pixels == b.pixels; }

ImageDiff device_vs_reference(const Volume& v, const RenderSettings& s) {
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  return compare_images(test::render_reference(v, s, cam), test::render_device(test::device_context(), v, s, cam));
}

}  // namespace

TEST_CASE("device matches reference for the tf classifier and every blend mode", "[device][render][tf]") {
  const Volume volumes[] = {make_procedural("marschner-lobb:32", 1),
                            load_volume_file(VOLRENDER_SOURCE_DIR "/data/derived/ironProt_68x68x68.a5.bin", {})};
  struct Case {
    const char* name;
    void (*apply)(RenderSettings&);
  };
  const Case cases[] = {
      {"tf shaded", [](RenderSettings&) {}},
      {"tf unshaded", [](RenderSettings& s) { s.shading = false; }},
      {"tf one-sided + gradient opacity", [](RenderSettings& s) { s.two_sided = false; s.gradient_opacity = true; }},
      {"tf shadows backward nearest",
       [](RenderSettings& s) { s.shadows = Shadows::rays; s.composite = Composite::backward; s.interp = Interp::nearest; }},
      {"tf headlight jitter", [](RenderSettings& s) { s.headlight = true; s.jitter = true; s.frame_index = 3; }},
      // A perspective headlight compiles L = -view direction (VR_LIGHT_AT_EYE); orthographic
      // rays start off the light, so they keep the per-sample light vector.
      {"tf headlight orthographic",
       [](RenderSettings& s) { s.headlight = true; s.camera.projection = Projection::orthographic; }},
      {"report classifier headlight", [](RenderSettings& s) { s.classifier = Classifier::report; s.headlight = true; }},
      {"isosurface tf headlight", [](RenderSettings& s) { s.blend = Blend::isosurface; s.iso_value = 0.45f; s.headlight = true; }},
      // The camera inside the box: the first sample lies at the headlight itself.
      {"tf headlight camera inside", [](RenderSettings& s) { s.headlight = true; s.camera.distance = 0.1f; }},
      {"report classifier headlight camera inside",
       [](RenderSettings& s) { s.classifier = Classifier::report; s.headlight = true; s.camera.distance = 0.1f; }},
      {"tf orthographic orbit clipped",
       [](RenderSettings& s) {
         s.camera.projection = Projection::orthographic;
         s.camera.azimuth = 35.0f;
         s.camera.elevation = 20.0f;
         s.clips = {{0, 0.1f, 0.7f}, {2, 0.0f, 0.8f}};
       }},
      {"mip", [](RenderSettings& s) { s.blend = Blend::mip; }},
      {"minip", [](RenderSettings& s) { s.blend = Blend::minip; }},
      {"average", [](RenderSettings& s) { s.blend = Blend::average; }},
      {"isosurface tf", [](RenderSettings& s) { s.blend = Blend::isosurface; s.iso_value = 0.45f; }},
      {"isosurface report classifier shadows",
       [](RenderSettings& s) { s.blend = Blend::isosurface; s.classifier = Classifier::report; s.shadows = Shadows::rays; }},
      {"report classifier jitter orthographic",
       [](RenderSettings& s) { s.classifier = Classifier::report; s.jitter = true; s.camera.projection = Projection::orthographic; }},
  };
  for (const Volume& v : volumes)
    for (const Case& c : cases) {
      RenderSettings s = tf_settings(40, 32);
      s.light_offset = {2.0f, 2.0f, 0.0f};
      c.apply(s);
      const ImageDiff d = device_vs_reference(v, s);
      INFO(v.source.name << ": " << c.name << ": max " << d.max_abs_error << " frac>1/255 " << d.frac_over_1_255);
      if (s.interp == Interp::nearest) {
        CHECK(d.frac_over_1_255 <= kNearestMaxFracOver);
        CHECK(d.mean_abs_error <= kNearestMaxMean);
      } else {
        // The device reads the TF from a 4096-entry table, the reference evaluates it exactly.
        CHECK(d.max_abs_error <= 1.0 / 255.0);
        CHECK(d.frac_over_1_255 == 0.0);
      }
    }
}

TEST_CASE("a fixed gradient maximum (--gradient-max) replaces the volume's own on both backends", "[device][render][tf]") {
  const Volume v = make_procedural("marschner-lobb:32", 1);
  const float own = reference::max_gradient_norm(reference::central_difference_gradient(v));
  REQUIRE(own > 0.0f);
  const auto& ctx = test::device_context();
  for (const bool report : {true, false}) {
    INFO((report ? "report classifier, boost 2" : "tf, gradient opacity"));
    RenderSettings s = tf_settings(40, 32);
    if (report) {
      s.classifier = Classifier::report;
      s.gradient_boost = 2.0f;
    } else {
      s.gradient_opacity = true;
    }
    const Camera cam = make_camera(s.camera, v, s.width, s.height);
    const Image dev_own = test::render_device(ctx, v, s, cam), ref_own = test::render_reference(v, s, cam);
    // The volume's own maximum given explicitly: the same bytes as leaving it out.
    s.gradient_max = own;
    CHECK(same_image(test::render_device(ctx, v, s, cam), dev_own));
    CHECK(same_image(test::render_reference(v, s, cam), ref_own));
    // Three times larger: another image, and still the device's equal to the reference's.
    s.gradient_max = 3.0f * own;
    const Image dev3 = test::render_device(ctx, v, s, cam);
    CHECK(compare_images(dev_own, dev3).max_abs_error > 1e-3);
    const ImageDiff d = compare_images(test::render_reference(v, s, cam), dev3);
    INFO("device vs reference: max " << d.max_abs_error);
    CHECK(d.max_abs_error <= 1.0 / 255.0);
    // Closed form: gradient opacity scales every sample's opacity by |g| / 1e30 < 1e-27, so the
    // image is the background to within that factor.
    if (!report) {
      s.gradient_max = 1e30f;
      for (const Image& img : {test::render_device(ctx, v, s, cam), test::render_reference(v, s, cam)}) {
        float largest = 0.0f;
        for (const glm::vec4& p : img.pixels) largest = std::max({largest, p.x, p.y, p.z, p.w});
        CHECK(largest <= 1e-25f);
      }
    }
  }
  RenderSettings bad = tf_settings(8, 8);
  for (const float g : {-1.0f, std::nanf(""), INFINITY}) {
    bad.gradient_max = g;
    CHECK_THROWS_WITH(validate(bad, v), Catch::Contains("--gradient-max"));
  }
}

TEST_CASE("opacity correction keeps the image when the step halves", "[device][render][tf]") {
  const Volume v = make_procedural("sphere:48", 1);
  RenderSettings s = tf_settings(48, 48, "plasma", "0:0,0.2:0,0.5:0.1,1:0.4");
  s.opacity_unit_distance = 0.01f;
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  const Image a = test::render_device(test::device_context(), v, s, cam);
  s.dt = 0.0025f;
  const Image b = test::render_device(test::device_context(), v, s, cam);
  const ImageDiff d = compare_images(a, b);
  INFO("dt 0.005 vs 0.0025: max " << d.max_abs_error << " mean " << d.mean_abs_error);
  // What remains is the sampling (quadrature) error of the two step sizes, not the opacity scale.
  CHECK(d.max_abs_error <= 0.02);
  CHECK(d.mean_abs_error <= 0.002);
  // Without correction the image would change visibly: the same TF with U = dt per render.
  s.opacity_unit_distance = s.dt;
  const Image c = test::render_device(test::device_context(), v, s, cam);
  CHECK(compare_images(a, c).max_abs_error > 0.05);
}

TEST_CASE("MIP, MinIP and average equal the maximum, minimum and mean along each ray", "[render][tf]") {
  const Volume v = make_procedural("marschner-lobb:24", 1);
  RenderSettings s = test::buffer_fetch_settings();
  s.width = 16;
  s.height = 12;
  s.classifier = Classifier::tf;
  s.tf = identity_tf();
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  const auto gd = reference::central_difference_gradient(v);
  const reference::SampledVolume sv{v, gd, reference::max_gradient_norm(gd)};
  for (Blend blend : {Blend::mip, Blend::minip, Blend::average}) {
    s.blend = blend;
    const Image img = reference::render(sv, s, cam);
    int hits = 0;
    for (int py = 0; py < s.height; ++py)
      for (int px = 0; px < s.width; ++px) {
        glm::vec3 o, d;
        reference::primary_ray(cam, px, py, o, d);
        float t0, t1;
        if (!reference::ray_box_intersect(o, d, v.box_min(), v.box_max(), t0, t1)) continue;
        t0 = std::max(t0, 0.0f);
        double mx = -1e30, mn = 1e30, sum = 0;
        int n = 0;
        for (float t = t0; t <= t1; t = t0 + float(++n) * s.dt) {
          const double rho = reference::sample_trilinear(sv, o + t * d);
          mx = std::max(mx, rho);
          mn = std::min(mn, rho);
          sum += rho;
        }
        const double want = blend == Blend::mip ? mx : blend == Blend::minip ? mn : sum / n;
        INFO("pixel " << px << "," << py);
        CHECK(img.at(px, py).x == Approx(want).margin(1e-4));
        ++hits;
      }
    CHECK(hits > 50);
  }
}

TEST_CASE("orthographic rays are parallel and tile the view height", "[render]") {
  Camera cam;
  cam.position = {0.5f, 0.5f, -2.0f};
  cam.look_at = {0.5f, 0.5f, 0.5f};
  cam.width = 8;
  cam.height = 6;
  cam.projection = Projection::orthographic;
  cam.ortho_half_height = 0.75f;
  glm::vec3 o0, d0, o1, d1;
  reference::primary_ray(cam, 0, 0, o0, d0);
  for (int py = 0; py < cam.height; ++py)
    for (int px = 0; px < cam.width; ++px) {
      reference::primary_ray(cam, px, py, o1, d1);
      CHECK(glm::length(d1 - d0) == 0.0f);
      CHECK(glm::dot(o1 - cam.position, d0) == Approx(0.0f).margin(1e-6));
    }
  // Pixel centres span the view height minus one pixel.
  glm::vec3 top, bottom, d;
  reference::primary_ray(cam, 0, 0, top, d);
  reference::primary_ray(cam, 0, cam.height - 1, bottom, d);
  CHECK(top.y - bottom.y == Approx(1.5f * (1.0f - 1.0f / 6.0f)));
}

TEST_CASE("orbit cameras follow vtkCamera Azimuth then Elevation", "[render]") {
  Volume v = make_procedural("sphere:8", 1);  // box [0,1]^3, centre 0.5
  CameraSpec spec;
  spec.distance = 2.0f;
  Camera c = make_camera(spec, v, 10, 10);
  CHECK(c.position.x == Approx(0.5f));
  CHECK(c.position.z == Approx(2.5f));  // starts on the +z side
  spec.azimuth = 90.0f;
  c = make_camera(spec, v, 10, 10);
  CHECK(c.position.x == Approx(2.5f));  // azimuth +90 moves the camera to +x
  CHECK(c.position.z == Approx(0.5f).margin(1e-5));
  spec.azimuth = 0.0f;
  spec.elevation = 30.0f;
  c = make_camera(spec, v, 10, 10);
  CHECK(c.position.y == Approx(0.5f + 2.0f * std::sin(glm::radians(30.0f))));  // elevation raises it
  CHECK(c.position.z == Approx(0.5f + 2.0f * std::cos(glm::radians(30.0f))));
  spec.position = glm::vec3(0.0f);
  CHECK_THROWS_AS(make_camera(spec, v, 10, 10), InputError);
}

TEST_CASE("clipping planes remove the volume beyond them", "[device][render]") {
  Volume v;
  v.dims = {16, 16, 16};
  v.density.assign(v.voxel_count(), 0.0f);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 10; i < 16; ++i) v.density[v.index(i, j, k)] = 1.0f;
  v.source.file_spacing = glm::dvec3(1.0);
  place_in_world(v, WorldUnits::normalized);
  RenderSettings s = test::buffer_fetch_settings();
  s.width = s.height = 24;
  s.clips = {{0, 0.0f, 0.55f}};  // density starts at x = 9/15 = 0.6 (trilinear support from 0.5625)
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  for (const Image& img : {test::render_reference(v, s, cam), test::render_device(test::device_context(), v, s, cam)})
    for (const auto& p : img.pixels) REQUIRE(p == glm::vec4(0.0f));
  s.clips = {{0, 0.5f, 1.0f}};
  const Image kept = test::render_device(test::device_context(), v, s, cam);
  double total = 0;
  for (const auto& p : kept.pixels) total += p.w;
  CHECK(total > 1.0);
}

TEST_CASE("jitter is deterministic and offsets the samples within one step", "[render]") {
  CHECK(reference::jitter_offset(3, 4, 5) == reference::jitter_offset(3, 4, 5));
  double sum = 0;
  for (uint32_t i = 0; i < 4096; ++i) {
    const float j = reference::jitter_offset(i % 64, i / 64, 7);
    REQUIRE(j >= 0.0f);
    REQUIRE(j < 1.0f);
    sum += j;
  }
  CHECK(sum / 4096 == Approx(0.5).margin(0.02));
  CHECK(reference::jitter_offset(1, 1, 0) != reference::jitter_offset(1, 1, 1));
}
