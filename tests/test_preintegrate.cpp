// Pre-integrated classification (--preintegrate): the host's table against closed forms (a
// constant segment is the post-classified sample with opacity correction; a linear ramp through
// a TF of linear opacity and constant colour has an integral in closed form), its symmetry, the
// reference's numerical segment integral against the same closed form, device against reference
// in every composite mode it takes, skipping that changes no bit, and the modes it refuses.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "device_fixture.h"
#include "image/compare.h"
#include "reference/raymarch.h"
#include "render/lut.h"
#include "run_cli.h"
#include "scene/transfer_function.h"
#include "temp_dir.h"
#include "volume/procedural.h"
#include "volume/volume.h"

using namespace vr;
using vr::test::line_count;
using vr::test::run_volrender;

namespace {

constexpr int kN = VR_PREINT_SIZE;

// Constant colour, opacity m * density: tau(s) = -ln(1 - m s) / u, whose integral over density is
// G(S) = ((1 - m S) ln(1 - m S) + m S) / m, so a segment of length L from s_f to s_b has opacity
// 1 - exp(-L / (u (s_b - s_f)) (G(s_b) - G(s_f))) and colour c times it.
constexpr float kSlope = 0.8f;
const glm::vec3 kColour(0.2f, 0.5f, 0.9f);

std::shared_ptr<const TransferFunction> linear_tf() {
  auto tf = std::make_shared<TransferFunction>();
  tf->colors = {{0.0f, kColour}, {1.0f, kColour}};
  tf->opacity = {{0.0f, 0.0f}, {1.0f, kSlope}};
  return tf;
}

double closed_form_alpha(double s_f, double s_b, double length, double unit) {
  auto G = [](double s) { return ((1.0 - kSlope * s) * std::log(1.0 - kSlope * s) + kSlope * s) / kSlope; };
  const double optical = s_f == s_b ? -length * std::log(1.0 - kSlope * s_f) / unit
                                    : length / (unit * (s_b - s_f)) * (G(s_b) - G(s_f));
  return 1.0 - std::exp(-optical);
}

RenderSettings preint_settings(std::shared_ptr<const TransferFunction> tf) {
  RenderSettings s = test::buffer_fetch_settings();
  s.classifier = Classifier::tf;
  s.tf = std::move(tf);
  s.preintegrate = true;
  s.dt = 0.02f;
  s.opacity_unit_distance = 0.01f;
  return s;
}

}  // namespace

TEST_CASE("pre-integration table: the diagonal is the post-classified sample, opacity corrected for dt", "[preint]") {
  const RenderSettings s = preint_settings(std::make_shared<TransferFunction>(
      make_preset_transfer_function("viridis", std::string_view("0:0,0.3:0.1,0.5:0.9,1:0.4"))));
  const std::vector<glm::vec4> table = make_preintegration_table(s);
  REQUIRE(table.size() == size_t(kN) * kN);
  for (int f = 0; f < kN; ++f) {
    const float density = float(f) / float(kN - 1);
    const glm::vec4 tf = s.tf->evaluate(density);
    const float a = 1.0f - std::pow(1.0f - tf.w, s.dt / s.opacity_unit_distance);
    const glm::vec4 e = table[size_t(f) * kN + size_t(f)];
    INFO("density " << density);
    CHECK(e.w == Approx(a).margin(2e-3));  // the TF baked into lut_size entries, sampled between them
    for (int c = 0; c < 3; ++c) CHECK(e[c] == Approx(tf[c] * a).margin(2e-3));
  }
}

TEST_CASE("pre-integration table and reference segments equal the closed form of a linear ramp", "[preint]") {
  RenderSettings s = preint_settings(linear_tf());
  const std::vector<glm::vec4> table = make_preintegration_table(s);
  double worst_table = 0, worst_reference = 0;
  for (int f = 0; f < kN; f += 17)
    for (int b = 0; b < kN; b += 13) {
      const double s_f = double(f) / (kN - 1), s_b = double(b) / (kN - 1);
      const double want = closed_form_alpha(s_f, s_b, s.dt, s.opacity_unit_distance);
      const glm::vec4 e = table[size_t(b) * kN + size_t(f)];
      worst_table = std::max(worst_table, std::fabs(e.w - want));
      for (int c = 0; c < 3; ++c) worst_table = std::max(worst_table, std::fabs(e[c] - kColour[c] * want));
      const glm::vec4 r = reference::classify_segment(s, float(s_f), float(s_b), s.dt);
      worst_reference = std::max(worst_reference, std::fabs(r.w - want));
      for (int c = 0; c < 3; ++c) worst_reference = std::max(worst_reference, std::fabs(r[c] - kColour[c] * want));
    }
  INFO("largest error: table " << worst_table << ", reference " << worst_reference);
  CHECK(worst_table < 1e-5);      // midpoint sub-steps of half a table step (1e-6 measured)
  CHECK(worst_reference < 1e-6);  // sub-steps of 1/4096 in double (5e-8 measured)
  // A segment of another length: the reference integrates it at that length.
  const glm::vec4 r = reference::classify_segment(s, 0.1f, 0.9f, 0.5f * s.dt);
  CHECK(r.w == Approx(closed_form_alpha(0.1, 0.9, 0.5 * s.dt, s.opacity_unit_distance)).margin(2e-6));
}

TEST_CASE("pre-integration table: opacity is symmetric in front and back, colour is not", "[preint]") {
  // Opaque red at low density, blue above: a segment seen from its low end is redder.
  auto tf = std::make_shared<TransferFunction>();
  tf->colors = {{0.0f, {1.0f, 0.0f, 0.0f}}, {0.45f, {1.0f, 0.0f, 0.0f}}, {0.55f, {0.0f, 0.0f, 1.0f}},
                {1.0f, {0.0f, 0.0f, 1.0f}}};
  tf->opacity = {{0.0f, 0.6f}, {1.0f, 0.6f}};
  const std::vector<glm::vec4> table = make_preintegration_table(preint_settings(tf));
  double asymmetry = 0;
  for (int f = 0; f < kN; f += 5)
    for (int b = 0; b < kN; b += 7) {
      const glm::vec4 fb = table[size_t(b) * kN + size_t(f)], bf = table[size_t(f) * kN + size_t(b)];
      asymmetry = std::max(asymmetry, double(std::fabs(fb.w - bf.w)));
    }
  CHECK(asymmetry < 1e-5);
  const glm::vec4 low_front = table[size_t(kN - 1) * kN], high_front = table[size_t(kN - 1)];
  CHECK(low_front.x > 2.0f * low_front.z);
  CHECK(high_front.z > 2.0f * high_front.x);
}

TEST_CASE("stage: the kernel's segment lookup matches the reference's segment integral", "[device][stage][preint]") {
  // Red at low density, blue above, a smooth opacity: front and back tell apart.
  auto tf = std::make_shared<TransferFunction>();
  tf->colors = {{0.0f, {1.0f, 0.0f, 0.0f}}, {0.3f, {1.0f, 0.1f, 0.0f}}, {0.7f, {0.0f, 0.1f, 1.0f}},
                {1.0f, {0.0f, 0.0f, 1.0f}}};
  tf->opacity = {{0.0f, 0.05f}, {0.5f, 0.5f}, {1.0f, 0.3f}};
  const RenderSettings s = preint_settings(tf);
  const std::vector<glm::vec4> table = make_preintegration_table(s);
  std::vector<glm::vec4> in;
  for (int i = 0; i < 400; ++i) {
    const float f = float((i * 37) % 101) / 100.0f, b = float((i * 53 + 11) % 103) / 102.0f;
    in.emplace_back(f, b, i % 4 == 0 ? 0.25f + 0.5f * float(i % 7) / 7.0f : 1.0f, 0.0f);
  }
  const cl::Context& ctx = test::device_context();
  const cl::Program program(ctx, test::test_entry_files());
  cl::Kernel k(program, "stage_preint_segment");
  const std::vector<glm::vec4> lut = make_device_lut(s);
  cl::Buffer t(ctx, table.size() * sizeof(glm::vec4), CL_MEM_READ_ONLY), l(ctx, lut.size() * sizeof(glm::vec4), CL_MEM_READ_ONLY),
      x(ctx, in.size() * sizeof(glm::vec4), CL_MEM_READ_ONLY), out(ctx, in.size() * sizeof(glm::vec4), CL_MEM_WRITE_ONLY);
  t.write(ctx, table.data(), table.size() * sizeof(glm::vec4));
  l.write(ctx, lut.data(), lut.size() * sizeof(glm::vec4));
  x.write(ctx, in.data(), in.size() * sizeof(glm::vec4));
  k.set_arg(0, t);
  k.set_arg(1, l);
  k.set_arg(2, cl_int(lut.size()));
  k.set_arg(3, x);
  k.set_arg(4, out);
  const size_t n = in.size();
  k.launch(ctx, 1, &n, nullptr);
  std::vector<glm::vec4> got(n);
  out.read(ctx, got.data(), n * sizeof(glm::vec4));
  size_t bad = 0;
  double worst = 0;
  for (size_t i = 0; i < n; ++i) {
    const glm::vec4 want = reference::classify_segment(s, in[i].x, in[i].y, in[i].z * s.dt);
    // The table's discretisation (bilinear between 1/255 steps of density); a partial segment's
    // 16 sub-steps.
    const double tol = 2e-3;
    for (int c = 0; c < 4; ++c) {
      const double e = std::fabs(double(want[c]) - double(got[i][c]));
      worst = std::max(worst, e);
      if (e > tol && bad++ < 8)
        UNSCOPED_INFO("segment " << in[i].x << " -> " << in[i].y << " x" << in[i].z << " channel " << c << ": reference "
                                 << want[c] << ", device " << got[i][c]);
    }
  }
  INFO("largest difference " << worst);
  CHECK(bad == 0);
}

TEST_CASE("pre-integrated renders match the reference in every composite mode; skipping changes no bit", "[device][preint]") {
  const Volume v = make_procedural("marschner-lobb:24", 1);
  // A narrow opacity spike and a thin colour band.
  const auto tf = std::make_shared<TransferFunction>(make_preset_transfer_function(
      "magma", std::string_view("0:0,0.45:0,0.5:0.8,0.55:0,0.7:0,0.8:0.3,1:0.5")));
  struct Mode {
    const char* name;
    void (*set)(RenderSettings&);
  };
  const Mode modes[] = {
      {"forward, shaded", [](RenderSettings&) {}},
      {"backward", [](RenderSettings& s) { s.composite = Composite::backward; }},
      {"unshaded, jitter", [](RenderSettings& s) { s.shading = false, s.jitter = true, s.frame_index = 2; }},
      {"gradient opacity, one-sided", [](RenderSettings& s) { s.gradient_opacity = true, s.two_sided = false; }},
      {"shadow rays, early termination", [](RenderSettings& s) { s.shadows = Shadows::rays, s.early_termination = 0.9f; }},
      {"nearest, on the fly", [](RenderSettings& s) { s.interp = Interp::nearest, s.gradients = GradientStorage::on_the_fly; }},
      {"light volume", [](RenderSettings& s) { s.shadows = Shadows::volume, s.light_volume_max_dim = 16; }},
  };
  for (const Mode& m : modes) {
    RenderSettings s = preint_settings(tf);
    s.width = 40;
    s.height = 32;
    s.dt = 0.008f;
    s.opacity_unit_distance = 0.008f;
    s.camera.azimuth = 25.0f;
    s.camera.elevation = 15.0f;
    s.light_offset = {2.0f, 3.0f, 0.0f};
    m.set(s);
    INFO(m.name);
    const Camera cam = make_camera(s.camera, v, s.width, s.height);
    const Image device = test::render_device(test::device_context(), v, s, cam);
    const Image reference = test::render_reference(v, s, cam);
    const ImageDiff d = compare_images(reference, device);
    INFO("max error " << d.max_abs_error << ", mean " << d.mean_abs_error);
    CHECK(test::channel_sum(reference) > 1.0);
    // The table's discretisation (256 entries a density axis, bilinear) against the reference's
    // exact segment integral: at most 0.011 measured on PoCL (nearest, on the fly), 0.007 else.
    CHECK(d.max_abs_error < 0.02);
    CHECK(d.mean_abs_error < 2e-3);
    RenderSettings no_skip = s;
    no_skip.empty_space_skipping = false;
    const Image full = test::render_device(test::device_context(), v, no_skip, cam);
    CHECK(std::memcmp(full.pixels.data(), device.pixels.data(), device.pixels.size() * sizeof(glm::vec4)) == 0);
  }
}

TEST_CASE("pre-integrated segments of noise through a two-colour TF: front and back, each order, as the reference", "[device][preint]") {
  // Random densities a voxel apart and a coarse step: every segment spans a wide density range,
  // and the TF's colour runs from red to blue, so a segment seen from the other end differs.
  Volume v;
  v.dims = {12, 10, 9};
  v.density.resize(v.voxel_count());
  for (size_t i = 0; i < v.density.size(); ++i) v.density[i] = float((i * 2654435761u) % 1000u) / 999.0f;
  v.source.file_spacing = {1.0, 1.0, 1.0};
  place_in_world(v, WorldUnits::normalized);
  auto tf = std::make_shared<TransferFunction>();
  tf->colors = {{0.0f, {1.0f, 0.0f, 0.0f}}, {1.0f, {0.0f, 0.0f, 1.0f}}};
  tf->opacity = {{0.0f, 0.3f}, {1.0f, 0.3f}};
  for (Composite order : {Composite::forward, Composite::backward}) {
    RenderSettings s = preint_settings(tf);
    s.composite = order;
    s.width = s.height = 24;
    s.dt = 0.04f;
    s.opacity_unit_distance = 0.04f;
    s.shading = false;
    s.camera.azimuth = 20.0f;
    INFO(mode_name(order));
    const Camera cam = make_camera(s.camera, v, s.width, s.height);
    const ImageDiff d = compare_images(test::render_reference(v, s, cam), test::render_device(test::device_context(), v, s, cam));
    INFO("max error " << d.max_abs_error << ", mean " << d.mean_abs_error);
    CHECK(d.max_abs_error < 1e-3);  // 8e-6 measured on PoCL: a linear TF is linear in the table too
  }
}

TEST_CASE("pre-integrated skipping over runs of empty cubes changes no bit", "[device][preint]") {
  // Two slabs across x in empty space, viewed nearly along x: a thick one whose density falls
  // through the spike at x = 14.25 (the macrocells are 8 voxels: its cell ends at 16) and a thin
  // one that rises and falls through it at 34.4 and 37.6 (its cell ends at 40); the cells between
  // and beyond are empty, in runs. A step of about 3 voxels can jump from a sample before such a
  // crossing (more than the voxel of margin around each cell's value range from the face) to one
  // in the empty cube beyond: that segment is visible, so skipping it, or the one into the run
  // after the thin slab, changes the image.
  Volume v;
  v.dims = {48, 24, 24};
  v.density.resize(v.voxel_count());
  for (size_t i = 0; i < v.density.size(); ++i) {
    const float x = float(i % size_t(v.dims.x));
    v.density[i] = 0.8f * std::max(std::clamp((15.0f - x) / 2.0f, 0.0f, 1.0f),
                                   std::clamp(1.0f - std::fabs(x - 36.0f) / 2.5f, 0.0f, 1.0f));
  }
  v.source.file_spacing = {1.0, 1.0, 1.0};
  place_in_world(v, WorldUnits::normalized);
  const auto tf = std::make_shared<TransferFunction>(
      make_preset_transfer_function("viridis", std::string_view("0:0,0.29:0,0.3:0.9,0.31:0,1:0")));
  for (Composite order : {Composite::forward, Composite::backward})
    for (bool jitter : {false, true}) {
      RenderSettings s = preint_settings(tf);
      s.composite = order;
      s.jitter = jitter;
      s.frame_index = 3;
      s.width = 40;
      s.height = 24;
      s.dt = 0.06f;  // 2.9 voxels
      s.opacity_unit_distance = 0.06f;
      s.camera.azimuth = 80.0f;
      s.camera.elevation = 10.0f;
      INFO(mode_name(order) << (jitter ? ", jitter" : ""));
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      const Image device = test::render_device(test::device_context(), v, s, cam);
      CHECK(test::channel_sum(device) > 1.0);
      RenderSettings no_skip = s;
      no_skip.empty_space_skipping = false;
      const Image full = test::render_device(test::device_context(), v, no_skip, cam);
      CHECK(std::memcmp(full.pixels.data(), device.pixels.data(), device.pixels.size() * sizeof(glm::vec4)) == 0);
    }
}

TEST_CASE("pre-integration outside tf + composite is refused with one line", "[cli][preint]") {
  const std::string tf = " --colormap viridis --opacity-points 0:0,1:1";
  for (const char* flags : {"", " --blend mip", " --blend isosurface", " --blend average"}) {
    const bool with_tf = std::string(flags).find("--blend") != std::string::npos;
    const auto r = run_volrender(std::string("render --procedural sphere:8 --width 8 --height 8 --backend reference "
                                             "--preintegrate --out x.png") +
                                 (with_tf ? tf : "") + flags);
    INFO(flags << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find("--preintegrate needs --classifier tf with --blend composite") != std::string::npos);
  }
}

TEST_CASE("bench reports the pre-integration table's build, and only with --preintegrate", "[device][cli][preint]") {
  const vr::test::TempDir dir;
  const std::string json = (dir.path / "b.json").string();
  const std::string scene = "bench --procedural marschner-lobb:16 --width 16 --height 16 --runs 1 --warmup 1 "
                            "--no-reference --colormap magma --opacity-points 0:0,0.5:0.8,1:0 --json " + json;
  auto r = run_volrender(scene + " --preintegrate");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("pre-integration table") != std::string::npos);
  auto j = nlohmann::json::parse(vr::test::read_text(json));
  CHECK(j["kernels"]["preintegration_host_ms"].get<double>() > 0.0);  // built once, by the warm-up frame
  r = run_volrender(scene);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("pre-integration table") == std::string::npos);
  j = nlohmann::json::parse(vr::test::read_text(json));
  CHECK(j["kernels"]["preintegration_host_ms"].is_null());
}
