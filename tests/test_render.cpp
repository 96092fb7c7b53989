// The renderer: device against reference for every mode, analytic and property checks
// (constant-density opacity, empty volume, shadows never brighten, camera convention),
// forward vs backward, determinism across runs, tiles and work-group shapes.
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include <catch2/catch.hpp>

#include "device_fixture.h"
#include "render/params.h"
#include "image/compare.h"
#include "reference/gradient.h"
#include "reference/raymarch.h"
#include "render/device_volume.h"
#include "render/renderer.h"
#include "scene/transfer_function.h"
#include "volume/load.h"
#include "volume/procedural.h"

using namespace vr;

namespace {

Volume constant_volume(glm::ivec3 dims, float value) {
  Volume v;
  v.dims = dims;
  v.density.assign(v.voxel_count(), value);
  v.source.file_spacing = glm::dvec3(1.0);
  place_in_world(v, WorldUnits::normalized);
  return v;
}

RenderSettings small(int w, int h) {
  RenderSettings s = test::buffer_fetch_settings();
  s.width = w;
  s.height = h;
  return s;
}

Image render_ref(const Volume& v, const RenderSettings& s) {
  return test::render_reference(v, s, make_camera(s.camera, v, s.width, s.height));
}
Image render_dev(const Volume& v, const RenderSettings& s) {
  return test::render_device(test::device_context(), v, s, make_camera(s.camera, v, s.width, s.height));
}

double max_linear_difference(const Image& a, const Image& b) {
  double m = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) m = std::fmax(m, std::fabs(double(a.pixels[i][c]) - double(b.pixels[i][c])));
  return m;
}

bool same_bytes(const Image& a, const Image& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)) == 0;
}

}  // namespace

TEST_CASE("device matches reference for every interpolator, compositor and shadow mode", "[device][render]") {
  const Volume volumes[] = {make_procedural("plume:32", 1), make_procedural("marschner-lobb:24", 1),
                            load_volume_file(VOLRENDER_SOURCE_DIR "/data/derived/carotid_76x49x45.a5.bin", {})};
  for (const Volume& v : volumes)
    for (Interp interp : {Interp::trilinear, Interp::nearest})
      for (Composite comp : {Composite::forward, Composite::backward})
        for (Shadows sh : {Shadows::none, Shadows::rays, Shadows::volume}) {
          RenderSettings s = small(48, 40);
          s.interp = interp;
          s.composite = comp;
          s.shadows = sh;
          s.light_offset = {5.0f, 0.0f, 0.0f};
          const ImageDiff d = compare_images(render_ref(v, s), render_dev(v, s));
          INFO(v.source.name << (interp == Interp::nearest ? " nearest" : " trilinear")
                             << (comp == Composite::forward ? " forward" : " backward")
                             << (sh == Shadows::rays ? " shadow rays" : sh == Shadows::volume ? " light volume" : "")
                             << ": max " << d.max_abs_error << " mean "
                             << d.mean_abs_error << " frac>1/255 " << d.frac_over_1_255);
          if (interp == Interp::trilinear) {
            // Same samples, float rounding only (exp, division, summation order): 1e-4 per channel.
            CHECK(d.max_abs_error <= 1e-4);
          } else {
            // A sample exactly between two voxels may round to either: bound the affected pixels.
            CHECK(d.frac_over_1_255 <= kNearestMaxFracOver);
        CHECK(d.mean_abs_error <= kNearestMaxMean);
          }
        }
}

TEST_CASE("densities read from a 3-D image match the buffer path", "[device][render]") {
  const auto& ctx = test::device_context();
  if (!ctx.device().image_support) {
    WARN("the device has no image support: only the refusal is checked");
    const Volume v = make_procedural("sphere:8", 1);
    CHECK_THROWS_AS(DeviceVolume(ctx, v, GradientStorage::stored, DensityFetch::image), cl::DeviceLimitError);
    return;
  }
  const Volume volumes[] = {make_procedural("plume:32", 1), make_procedural("marschner-lobb:24", 1)};
  const auto tf = std::make_shared<TransferFunction>(make_preset_transfer_function("magma", std::string_view("0:0,0.2:0,0.6:0.3,1:0.6")));
  for (const Volume& v : volumes) {
    const DeviceVolume buffer(ctx, v, GradientStorage::stored, DensityFetch::buffer),
        image(ctx, v, GradientStorage::stored, DensityFetch::image);
    REQUIRE(image.density_fetch() == DensityFetch::image);
    CHECK(image.device_bytes() == buffer.device_bytes() + v.voxel_count() * sizeof(float));
    for (int mode = 0; mode < 8; ++mode) {
      RenderSettings s = small(40, 32);
      s.interp = mode % 2 ? Interp::nearest : Interp::trilinear;
      s.shadows = mode % 4 >= 2 ? Shadows::rays : Shadows::none;
      if (mode >= 4) {
        s.classifier = Classifier::tf;
        s.tf = tf;
        s.blend = mode == 7 ? Blend::mip : Blend::composite;
      }
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      DeviceRenderer r(ctx);
      const Image a = r.render(buffer, s, cam), b = r.render(image, s, cam);
      const ImageDiff d = compare_images(a, b);
      INFO(v.source.name << " mode " << mode << ": max " << d.max_abs_error << " mean " << d.mean_abs_error);
      // Hardware filters may quantise the weights (8 bits on many GPUs): a small mean error,
      // bounded per pixel by the render tolerance. CPU devices filter in float: rounding only.
      CHECK(d.mean_abs_error <= 0.5 / 255.0);
      // Nearest reads the buffer path's voxel at integer coordinates: the same bits.
      if (s.interp == Interp::nearest) CHECK(same_bytes(a, b));
      // And against the scalar reference directly.
      const ImageDiff ref = compare_images(test::render_reference(v, s, cam), b);
      INFO("image fetch vs reference: max " << ref.max_abs_error << ", frac > 1/255 " << ref.frac_over_1_255);
      if (s.interp == Interp::nearest) {
        CHECK(ref.frac_over_1_255 <= kNearestMaxFracOver);
        CHECK(ref.mean_abs_error <= kNearestMaxMean);
      } else {
        CHECK(ref.max_abs_error <= (ctx.device().type & CL_DEVICE_TYPE_GPU ? 4.0 / 255.0 : 1e-4));
      }
      CHECK(d.max_abs_error <= (ctx.device().type & CL_DEVICE_TYPE_GPU ? 4.0 / 255.0 : 1e-4));
      // Skipping decides on the buffer's min/max either way: the image stays the same.
      s.empty_space_skipping = false;
      if (s.blend == Blend::composite) CHECK(same_bytes(b, r.render(image, s, cam)));
    }
  }
}

TEST_CASE("automatic density fetch picks images on GPUs that have them", "[render]") {
  cl::DeviceInfo d;
  d.type = CL_DEVICE_TYPE_GPU;
  d.image_support = true;
  d.image3d_max[0] = d.image3d_max[1] = d.image3d_max[2] = 2048;
  CHECK(resolve_density_fetch(DensityFetch::automatic, d, {256, 256, 256}) == DensityFetch::image);
  CHECK(resolve_density_fetch(DensityFetch::automatic, d, {4096, 16, 16}) == DensityFetch::buffer);
  CHECK(resolve_density_fetch(DensityFetch::buffer, d, {256, 256, 256}) == DensityFetch::buffer);
  d.type = CL_DEVICE_TYPE_CPU;  // emulated images: slower (volrender bench --density-fetch)
  CHECK(resolve_density_fetch(DensityFetch::automatic, d, {256, 256, 256}) == DensityFetch::buffer);
  CHECK(resolve_density_fetch(DensityFetch::image, d, {256, 256, 256}) == DensityFetch::image);
  d.type = CL_DEVICE_TYPE_GPU | CL_DEVICE_TYPE_CPU;  // Oclgrind's simulator says both
  CHECK(resolve_density_fetch(DensityFetch::automatic, d, {256, 256, 256}) == DensityFetch::buffer);
  d.type = CL_DEVICE_TYPE_GPU;
  d.image_support = false;
  CHECK(resolve_density_fetch(DensityFetch::automatic, d, {256, 256, 256}) == DensityFetch::buffer);
}

TEST_CASE("forward and backward compositing agree", "[device][render]") {
  const Volume v = make_procedural("plume:32", 3);
  RenderSettings s = small(40, 40);
  s.shadows = Shadows::rays;
  s.early_termination = 1.0f;  // forward would otherwise stop early; backward never does
  const Image f_ref = render_ref(v, s), f_dev = render_dev(v, s);
  s.composite = Composite::backward;
  const Image b_ref = render_ref(v, s), b_dev = render_dev(v, s);
  CHECK(max_linear_difference(f_ref, b_ref) <= 1e-5);
  CHECK(max_linear_difference(f_dev, b_dev) <= 1e-5);
}

TEST_CASE("a constant-density box has opacity 1 - exp(-density dt K)", "[device][render]") {
  const float rho = 0.8f;
  const Volume v = constant_volume({9, 9, 9}, rho);
  RenderSettings s = small(21, 21);
  s.dt = 0.013f;
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  const Image ref = test::render_reference(v, s, cam);
  const Image dev = test::render_device(test::device_context(), v, s, cam);
  const CameraBasis b = camera_basis(cam);
  const float tan_half = std::tan(glm::radians(cam.fov_degrees) * 0.5f);
  int checked = 0;
  for (int py = 0; py < s.height; ++py)
    for (int px = 0; px < s.width; ++px) {
      const float x = (2.0f * (float(px) + 0.5f) / float(s.width) - 1.0f) * tan_half;
      const float y = (1.0f - 2.0f * (float(py) + 0.5f) / float(s.height)) * tan_half;
      const glm::vec3 d = glm::normalize(b.forward + x * b.right + y * b.up);
      float t0, t1;
      if (!reference::ray_box_intersect(cam.position, d, v.box_min(), v.box_max(), t0, t1)) {
        CHECK(ref.at(px, py).w == 0.0f);
        CHECK(dev.at(px, py).w == 0.0f);
        continue;
      }
      const float steps = (t1 - std::max(t0, 0.0f)) / s.dt;
      const float frac = steps - std::floor(steps);
      if (frac < 0.05f || frac > 0.95f) continue;  // K is ambiguous under rounding
      const double K = std::floor(steps) + 1;
      const double want = 1.0 - std::exp(-double(rho) * s.dt * K);
      INFO("pixel " << px << "," << py << " K " << K);
      CHECK(ref.at(px, py).w == Approx(want).epsilon(1e-5));
      CHECK(dev.at(px, py).w == Approx(want).epsilon(1e-5));
      ++checked;
    }
  CHECK(checked > 100);
}

TEST_CASE("an empty volume renders exactly the background", "[device][render]") {
  const Volume v = constant_volume({12, 10, 8}, 0.0f);
  RenderSettings s = small(24, 16);
  s.shadows = Shadows::rays;
  for (const Image& img : {render_ref(v, s), render_dev(v, s)})
    for (const auto& p : img.pixels) REQUIRE(p == glm::vec4(0.0f));
  const glm::vec3 bg(0.2f, 0.3f, 0.4f);
  CHECK(over_background(render_dev(v, s).pixels[0], bg) == bg);
}

TEST_CASE("shadows never brighten a pixel", "[device][render]") {
  const Volume v = make_procedural("plume:32", 1);
  RenderSettings s = small(40, 40);
  s.light_offset = {5.0f, 0.0f, 0.0f};
  const Image lit = render_dev(v, s), lit_ref = render_ref(v, s);
  s.shadows = Shadows::rays;
  const Image shadowed = render_dev(v, s), shadowed_ref = render_ref(v, s);
  int darker = 0;
  for (size_t i = 0; i < lit.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      REQUIRE(shadowed.pixels[i][c] <= lit.pixels[i][c] + 1e-7f);
      REQUIRE(shadowed_ref.pixels[i][c] <= lit_ref.pixels[i][c] + 1e-7f);
      darker += shadowed.pixels[i][c] < lit.pixels[i][c] - 1e-4f;
    }
  CHECK(darker > 100);  // and they do darken the self-shadowed plume
}

TEST_CASE("the camera convention: +x world is on the left when looking along +z", "[render]") {
  // Density only in the x > 0.5 half: from the default camera (on -z, up +y), right = f x up = -x.
  Volume v = constant_volume({16, 16, 16}, 0.0f);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 9; i < 16; ++i) v.density[v.index(i, j, k)] = 1.0f;
  const RenderSettings s = small(32, 32);
  const Image img = render_ref(v, s);
  double left = 0, right = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) (x < 16 ? left : right) += img.at(x, y).w;
  CHECK(left > 10.0);
  CHECK(right == 0.0);
}

TEST_CASE("ray-box intersection handles axis-parallel rays and a camera inside the box", "[render]") {
  float t0, t1;
  CHECK(reference::ray_box_intersect({0.5f, 0.5f, -1.0f}, {0, 0, 1}, glm::vec3(0), glm::vec3(1), t0, t1));
  CHECK(t0 == Approx(1.0f));
  CHECK(t1 == Approx(2.0f));
  CHECK_FALSE(reference::ray_box_intersect({1.5f, 0.5f, -1.0f}, {0, 0, 1}, glm::vec3(0), glm::vec3(1), t0, t1));
  CHECK(reference::ray_box_intersect({0.5f, 0.5f, 0.5f}, {0, 0, 1}, glm::vec3(0), glm::vec3(1), t0, t1));
  CHECK(t0 == Approx(-0.5f));
  CHECK(t1 == Approx(0.5f));
  CHECK_FALSE(reference::ray_box_intersect({0.5f, 0.5f, 2.0f}, {0, 0, 1}, glm::vec3(0), glm::vec3(1), t0, t1));
}

TEST_CASE("a camera inside the volume renders the same on both backends", "[device][render]") {
  const Volume v = make_procedural("sphere:24", 1);
  RenderSettings s = small(32, 32);
  s.camera.position = glm::vec3(0.5f, 0.5f, 0.3f);
  s.camera.fov_degrees = 90.0f;
  const Image ref = render_ref(v, s), dev = render_dev(v, s);
  CHECK(compare_images(ref, dev).max_abs_error <= 1e-4);
  double total = 0;
  for (const auto& p : ref.pixels) total += p.w;
  CHECK(total > 1.0);
}

TEST_CASE("reference classifier: jet colormap and the report's formulas", "[render]") {
  CHECK(reference::jet_colormap(0.0f) == glm::vec3(0.0f, 0.0f, 0.5f));
  CHECK(reference::jet_colormap(0.5f) == glm::vec3(0.5f, 1.0f, 0.5f));
  CHECK(reference::jet_colormap(1.0f) == glm::vec3(0.5f, 0.0f, 0.0f));
  CHECK(reference::jet_colormap(-3.0f) == reference::jet_colormap(0.0f));
  // g_max = 0 gets no enhancement and never a NaN; zero gradient gets ambient only.
  const Volume v = constant_volume({4, 4, 4}, 0.5f);
  const auto gd = reference::central_difference_gradient(v);
  const reference::SampledVolume sv{v, gd, 0.0f};
  RenderSettings s;
  const glm::vec4 c = reference::classify_report(sv, s, glm::vec3(0.5f), {0, 0, 1}, {0, 5, 0}, 0.5f, glm::vec3(0.0f));
  // Ambient 0.05 on jet(0.5) = (0.5, 1, 0.5).
  CHECK(c.x == Approx(5.0f * 0.05f * 0.5f * 0.005f * 0.5f));
  CHECK(c.y == Approx(5.0f * 0.05f * 1.0f * 0.005f * 0.5f));
  CHECK(c.w == Approx(1.0f - std::exp(-0.5f * 0.005f)));
  // A strong gradient pushes transparency above 1: opacity clamps to 0 (the report's formula).
  const reference::SampledVolume sv2{v, gd, 1.0f};
  const glm::vec4 c2 = reference::classify_report(sv2, s, glm::vec3(0.5f), {0, 0, 1}, {0, 5, 0}, 0.5f, {1, 0, 0});
  CHECK(c2.w == 0.0f);
  CHECK(c2.x > 0.0f);
  // Viewer and light straight above (V = L = +y): a gradient along +y is lit head-on (N.L = 1,
  // R.V = 1), one along -y faces away from the light and gets ambient only, no highlight.
  const glm::vec3 p(0.5f), light(0.5f, 5.5f, 0.5f), view_dir(0, -1, 0), c_half(0.5f, 1.0f, 0.5f);
  const float scale = 5.0f * 0.005f * 0.5f * 1.05f;  // G dt rho boost, |g| = g_max
  const glm::vec4 lit = reference::classify_report(sv2, s, p, view_dir, light, 0.5f, {0, 1, 0});
  const glm::vec4 away = reference::classify_report(sv2, s, p, view_dir, light, 0.5f, {0, -1, 0});
  for (int i = 0; i < 3; ++i) {
    CHECK(lit[i] == Approx(scale * (0.05f * c_half[i] + c_half[i] + 1.0f)));
    CHECK(away[i] == Approx(scale * 0.05f * c_half[i]));
  }
}

TEST_CASE("device renders are deterministic across runs, tiles and work-group shapes", "[device][render]") {
  const auto& ctx = test::device_context();
  const Volume v = make_procedural("plume:32", 1);
  RenderSettings s = small(70, 50);  // not a multiple of the tile or group sizes
  s.shadows = Shadows::rays;
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  const DeviceVolume dv(ctx, v);
  DeviceRenderer r(ctx);
  r.set_progress_threshold(0);
  const Image a = r.render(dv, s, cam), b = r.render(dv, s, cam);
  CHECK(same_bytes(a, b));
  r.set_tile_size(16);
  CHECK(same_bytes(a, r.render(dv, s, cam)));
  // Every shape the device allows for this kernel: 1x1, non-powers of two, a full row, a column,
  // the largest group; each is honoured as asked (it fits) and gives the same bytes.
  const std::array<size_t, 2> chosen = r.last_local_size();
  const size_t limit = r.last_kernel_work_group_size();
  INFO("default shape " << chosen[0] << "x" << chosen[1] << ", kernel limit " << limit);
  REQUIRE(chosen[0] * chosen[1] <= limit);
  std::vector<std::array<size_t, 2>> shapes = {{1, 1}, {16, 4}, {3, 5}, {7, 1}, {1, 7}, {5, 3}};
  shapes.push_back({std::min<size_t>(limit, 70), 1});
  shapes.push_back({1, std::min<size_t>(limit, 50)});
  shapes.push_back({std::max<size_t>(1, limit / 2), size_t(limit >= 2 ? 2 : 1)});
  for (int tile : {16, 256}) {
    r.set_tile_size(tile);
    for (const auto& shape : shapes) {
      if (shape[0] * shape[1] > limit || shape[0] > ctx.device().max_work_item[0] ||
          shape[1] > ctx.device().max_work_item[1])
        continue;
      r.set_local_size(shape[0], shape[1]);
      const Image img = r.render(dv, s, cam);
      INFO("tile " << tile << ", work-group " << shape[0] << "x" << shape[1]);
      CHECK(r.last_local_size() == shape);
      CHECK(same_bytes(a, img));
    }
  }
  r.set_local_size(0, 0);  // back to the device's default
  CHECK(same_bytes(a, r.render(dv, s, cam)));
  CHECK(r.last_local_size() == chosen);
}

TEST_CASE("empty-space skipping leaves the image unchanged to the bit", "[device][render]") {
  const auto& ctx = test::device_context();
  Volume v = make_procedural("plume:96", 1);  // 48x96x48: several 8-voxel macrocells per axis
  for (bool tf : {false, true}) {
    RenderSettings s = small(64, 48);
    s.shadows = Shadows::rays;
    if (tf) {
      s.classifier = Classifier::tf;
      s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("magma", std::string_view("0:0,0.2:0,0.6:0.2,1:0.5")));
    }
    // Perspective, orthographic along +z (rays parallel to two axes: the leap's zero-direction
    // case), and nearest with jitter and a clip plane (a clip box inside the volume).
    for (int view = 0; view < 6; ++view) {
      const Composite comp = view % 2 ? Composite::backward : Composite::forward;
      s.composite = comp;
      s.camera.projection = view < 2 || view >= 4 ? Projection::perspective : Projection::orthographic;
      s.interp = view >= 4 ? Interp::nearest : Interp::trilinear;
      s.jitter = view >= 4;
      s.clips.clear();
      if (view >= 4) s.clips.push_back(ClipRange{0, 0.1f, 0.37f});
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      const DeviceVolume dv(ctx, v);
      DeviceRenderer r(ctx);
      s.empty_space_skipping = true;
      const Image skipped = r.render(dv, s, cam);
      const auto skipped_samples = r.last_times().primary_samples;
      const Image skipped_ref = test::render_reference(v, s, cam);
      s.empty_space_skipping = false;
      const Image full = r.render(dv, s, cam);
      const auto all_samples = r.last_times().primary_samples;
      INFO((tf ? "tf" : "report") << (comp == Composite::forward ? " forward" : " backward")
                                  << " view " << view << ": samples "
                                  << skipped_samples << " of " << all_samples);
      CHECK(same_bytes(skipped, full));
      CHECK(same_bytes(skipped_ref, test::render_reference(v, s, cam)));
      // The plume is mostly empty space; the TF's zero-opacity band below 0.2 empties more cells.
      CHECK(skipped_samples < (tf ? all_samples / 2 : all_samples * 9 / 10));
    }
  }
}

TEST_CASE("a renderer reused across transfer functions and volumes skips by the current ones", "[device][render]") {
  // The macrocell distances are cached per volume, classifier and table: every change must
  // rebuild them, or cells the new TF makes visible would be skipped.
  const auto& ctx = test::device_context();
  const Volume plume = make_procedural("plume:48", 1), sphere = make_procedural("sphere:24", 1);
  const DeviceVolume dp(ctx, plume), ds(ctx, sphere);
  RenderSettings narrow = small(40, 32), wide = small(40, 32), report = small(40, 32);
  narrow.classifier = wide.classifier = Classifier::tf;
  narrow.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("magma", std::string_view("0:0,0.6:0,0.8:0.5,1:0.5")));
  wide.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("magma", std::string_view("0:0,0.01:0.3,1:0.5")));
  DeviceRenderer reused(ctx);
  const std::pair<const DeviceVolume*, const RenderSettings*> sequence[] = {
      {&dp, &narrow}, {&dp, &wide}, {&dp, &narrow}, {&dp, &report}, {&ds, &report}, {&ds, &wide}, {&dp, &wide}, {&dp, &wide}};
  int step = 0;
  const DeviceVolume* last_volume = nullptr;
  const RenderSettings* last_settings = nullptr;
  for (const auto& [dv, s] : sequence) {
    const Volume& v = dv == &dp ? plume : sphere;
    const Camera cam = make_camera(s->camera, v, s->width, s->height);
    DeviceRenderer fresh(ctx);
    INFO("step " << step++);
    CHECK(same_bytes(reused.render(*dv, *s, cam), fresh.render(*dv, *s, cam)));
    // Rebuilt (timed) exactly when the volume or the classification changed.
    const bool changed = dv != last_volume || s != last_settings;
    CHECK((reused.last_times().leap_codes_ms > 0.0) == changed);
    last_volume = dv;
    last_settings = s;
  }
}

TEST_CASE("early ray termination changes a premultiplied image by at most 1 - threshold", "[device][render]") {
  const Volume v = make_procedural("sphere:32", 1);
  RenderSettings s = small(48, 48);
  s.classifier = Classifier::tf;
  s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("gray", std::string_view("0:0.3,1:0.9")));
  s.early_termination = 1.0f;
  const Image full = render_dev(v, s);
  s.early_termination = 0.99f;
  const Image early = render_dev(v, s), early_ref = render_ref(v, s);
  const ImageDiff d = compare_images(full, early);
  INFO("max " << d.max_abs_error);
  CHECK(d.max_abs_error <= 0.01 + 1e-5);
  CHECK(d.max_abs_error > 0.0);  // it did stop early somewhere
  CHECK(compare_images(early_ref, early).max_abs_error <= 1e-4);
}

TEST_CASE("the light volume approximates shadow rays", "[device][render]") {
  const Volume v = make_procedural("plume:48", 1);
  RenderSettings s = small(64, 64);
  s.light_offset = {5.0f, 0.0f, 0.0f};
  s.shadows = Shadows::rays;
  const Image rays = render_dev(v, s);
  s.shadows = Shadows::volume;
  const Image grid = render_dev(v, s);
  const ImageDiff d = compare_images(rays, grid);
  INFO("light volume vs shadow rays: max " << d.max_abs_error << " mean " << d.mean_abs_error);
  CHECK(d.mean_abs_error <= 0.5 / 255.0);
  CHECK(d.max_abs_error <= 8.0 / 255.0);
}

TEST_CASE("image comparison counts NaN and infinite pixels as the largest error", "[render]") {
  Image a(4, 2), b(4, 2);
  for (auto& p : a.pixels) p = glm::vec4(0.25f, 0.5f, 0.75f, 1.0f);
  b.pixels = a.pixels;
  CHECK(compare_images(a, b).max_abs_error == 0.0);
  b.pixels[3].y = std::nanf("");
  ImageDiff d = compare_images(a, b);
  CHECK(std::isinf(d.max_abs_error));
  CHECK(d.frac_over_1_255 == Approx(1.0 / 8.0));
  CHECK_FALSE(within(d, Tolerance{1.0, 0.5}));
  b.pixels[3].y = 0.5f;
  a.pixels[5].w = std::numeric_limits<float>::infinity();
  d = compare_images(a, b);
  CHECK(std::isinf(d.max_abs_error));
  CHECK(d.frac_over_1_255 == Approx(1.0 / 8.0));
}
