// Brick storage on the device (--storage bricks): the plan and its sizes on the host, then
// bricks against dense on the device (nearest: the same bytes; trilinear: within 1e-6) and
// against the reference, in every shading path that reads the volume.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include <catch2/catch.hpp>

#include "app/render_options.h"
#include "device_fixture.h"
#include "image/compare.h"
#include "render/bricks.h"
#include "render/device_backend.h"
#include "render/params.h"
#include "run_cli.h"
#include "temp_dir.h"
#include "volume/procedural.h"

using namespace vr;

namespace {

Volume make_volume(glm::ivec3 dims, glm::vec3 spacing, float (*field)(int, int, int)) {
  Volume v;
  v.dims = dims;
  v.spacing = spacing;
  v.origin = {0.1f, -0.2f, 0.05f};
  v.density.resize(v.voxel_count());
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int i = 0; i < dims.x; ++i) v.density[v.index(i, j, k)] = field(i, j, k);
  v.source.name = "test";
  return v;
}

// A blob that is exactly 0 a few voxels from its centre, on a background of 0.25 up to k = 16 and
// 0 above: of 29 planes, brick layers 0 (voxels 0..9) and 3 (23..28) are constant bricks of
// either value (but at the blob), layer 1 (7..17) ends on the step exactly at its last voxel, the
// one only the upper stored gradients' stencils reach.
float blob_on_step(int i, int j, int k) {
  const float r2 = float((i - 13) * (i - 13) + (j - 9) * (j - 9) + (k - 4) * (k - 4));
  const float blob = r2 < 16.0f ? 0.9f * (1.0f - r2 / 16.0f) * (1.0f - r2 / 16.0f) : 0.0f;
  return blob + (k <= 16 ? 0.25f : 0.0f);
}

// A blob around (x0, 1, 13) that leaves brick layer 0 (voxels 0..9) at 0.
float ramp_blob_at(int x0, int i, int j, int k) {
  const float r2 = float((i - x0) * (i - x0) + (j - 1) * (j - 1) + (k - 13) * (k - 13));
  return r2 < 12.0f ? 0.8f - 0.05f * r2 : 0.0f;
}
float ramp_blob(int i, int j, int k) { return ramp_blob_at(4, i, j, k); }
float ramp_blob_x0(int i, int j, int k) { return ramp_blob_at(0, i, j, k); }

bool same_bytes(const Image& a, const Image& b) {
  return a.pixels.size() == b.pixels.size() &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(glm::vec4)) == 0;
}

double max_abs_diff(const Image& a, const Image& b) {
  REQUIRE(a.pixels.size() == b.pixels.size());
  double m = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    for (int c = 0; c < 4; ++c) {
      const double e = std::fabs(double(a.pixels[i][c]) - double(b.pixels[i][c]));
      m = std::isnan(e) ? INFINITY : std::max(m, e);
    }
  return m;
}

// The 20x16 oblique view the device comparisons render, in gradient layout g and interpolation interp.
RenderSettings small_view_settings(GradientStorage g, Interp interp) {
  RenderSettings s = test::buffer_fetch_settings();
  s.width = 20;
  s.height = 16;
  s.gain = 20.0f;
  s.dt = 0.004f;
  s.camera.azimuth = 30.0f;
  s.camera.elevation = 20.0f;
  s.gradients = g;
  s.interp = interp;
  return s;
}

}  // namespace

TEST_CASE("brick plan: grid, constant bricks and their values, min/max per brick", "[host][bricks]") {
  // One non-zero voxel at (8, 8, 0) of a 17x17x3 zero volume: 2x2x1 bricks, and the voxel lies in
  // the range b*8-1 .. b*8+9 of every one of them.
  Volume v = make_volume({17, 17, 3}, glm::vec3(1.0f), [](int, int, int) { return 0.0f; });
  v.density[v.index(8, 8, 0)] = 0.5f;
  BrickPlan p = plan_bricks(v);
  CHECK(p.grid == glm::ivec3(2, 2, 1));
  CHECK(p.grid == macrocell_dims(v.dims));
  CHECK(p.occupied == 4);
  CHECK(p.constants.empty());
  // At (3, 3, 0) only brick (0, 0) sees it; the other three are the constant 0.
  v.density[v.index(8, 8, 0)] = 0.0f;
  v.density[v.index(3, 3, 0)] = 0.5f;
  p = plan_bricks(v);
  CHECK(p.occupied == 1);
  CHECK(p.index[0] == 0u);
  REQUIRE(p.constants.size() == 1);
  CHECK(p.constants[0] == 0.0f);
  for (size_t b = 1; b < 4; ++b) CHECK(p.index[b] == (kBrickConstant | 0u));
  CHECK(p.min_max[0] == glm::vec2(0.0f, 0.5f));
  CHECK(p.min_max[3] == glm::vec2(0.0f, 0.0f));
  // Two constants (0 and 0.25), each in the table once; -0 differs from 0 in its bits.
  const Volume step = make_volume({20, 12, 30}, glm::vec3(1.0f), [](int, int, int k) { return k >= 15 ? 0.25f : 0.0f; });
  p = plan_bricks(step);
  CHECK(p.grid == glm::ivec3(3, 2, 4));
  CHECK(p.constants == std::vector<float>{0.0f, 0.25f});
  // Layer 1 (voxels 7..17) sees the step; layers 0 (0..9), 2 (15..25) and 3 (23..29) are constant.
  CHECK(p.occupied == 6);
  CHECK(p.index[12] == (kBrickConstant | 1u));
  CHECK(p.index[0] == (kBrickConstant | 0u));
  Volume negzero = make_volume({9, 9, 9}, glm::vec3(1.0f), [](int, int, int) { return 0.0f; });
  negzero.density[0] = -0.0f;
  CHECK(plan_bricks(negzero).occupied == 1);
  Volume inf = make_volume({9, 9, 9}, glm::vec3(1.0f), [](int, int, int) { return INFINITY; });
  CHECK(plan_bricks(inf).occupied == 1);  // lerp(inf, inf) is NaN in the dense path: never constant
}

TEST_CASE("brick layout: sizes from the formula, within 1.5x of occupied bricks for stored gradients", "[host][bricks]") {
  const Volume v = make_volume({21, 18, 29}, {0.011f, 0.008f, 0.013f}, blob_on_step);
  const BrickPlan p = plan_bricks(v);
  REQUIRE(p.occupied > 0);
  CHECK(p.constants == std::vector<float>{0.25f, 0.0f});
  const size_t bricks = p.index.size();
  const BrickLayout stored = brick_layout(p, GradientStorage::stored), fly = brick_layout(p, GradientStorage::on_the_fly);
  CHECK(stored.slot_edge == 9);
  CHECK(fly.slot_edge == 11);
  CHECK(stored.constants_offset == bricks);
  CHECK(stored.atlas_offset % 4 == 0);
  CHECK(stored.total_floats == stored.atlas_offset + p.occupied * 729 * 4);
  CHECK(fly.total_floats == fly.atlas_offset + p.occupied * 1331);
  // The issue's bound: at most 1.5x (occupied x 8^3 voxels x 20 bytes) plus the index (and the
  // few constants). Stored: 9^3 x 16 = 11664 bytes a brick against 1.5 x 10240.
  const double index_bytes = double(stored.atlas_offset) * sizeof(float);
  CHECK(double(stored.bytes()) <= 1.5 * double(p.occupied) * 512.0 * 20.0 + index_bytes);
  // On the fly: 11^3 x 4 = 5324 bytes a brick, 2.6x its 8^3 x 4 bytes (stated in docs/performance.md).
  CHECK(double(fly.bytes()) == double(p.occupied) * 5324.0 + double(fly.atlas_offset) * sizeof(float));
  CHECK(dense_device_bytes(v.voxel_count(), GradientStorage::stored, DensityFetch::buffer) == v.voxel_count() * 20);
  CHECK(dense_device_bytes(v.voxel_count(), GradientStorage::on_the_fly, DensityFetch::image) == v.voxel_count() * 8);
}

TEST_CASE("storage auto takes bricks when they save at least a third; an image fetch asked for keeps dense", "[host][bricks]") {
  CHECK(resolve_storage(Storage::automatic, 300, 200, DensityFetch::buffer) == Storage::bricks);
  CHECK(resolve_storage(Storage::automatic, 300, 201, DensityFetch::buffer) == Storage::dense);
  CHECK(resolve_storage(Storage::automatic, 300, 10, DensityFetch::image) == Storage::dense);
  // An automatic fetch (an image on a GPU for the dense layout) leaves bricks in the running.
  CHECK(resolve_storage(Storage::automatic, 300, 200, DensityFetch::automatic) == Storage::bricks);
  CHECK(resolve_storage(Storage::automatic, 300, 201, DensityFetch::automatic) == Storage::dense);
  CHECK(resolve_storage(Storage::dense, 300, 10, DensityFetch::buffer) == Storage::dense);
  CHECK(resolve_storage(Storage::bricks, 300, 3000, DensityFetch::buffer) == Storage::bricks);
  RenderSettings s;
  s.storage = Storage::bricks;
  s.density_fetch = DensityFetch::image;
  const Volume v = make_procedural("sphere:8", 1);
  CHECK_THROWS_AS(validate(s, v), InputError);
  s.density_fetch = DensityFetch::automatic;
  CHECK_NOTHROW(validate(s, v));
}

TEST_CASE("bricks equal dense on the device and match the reference in every path", "[device][bricks]") {
  const cl::Context& ctx = test::device_context();
  struct Vol {
    const char* name;
    Volume v;
    bool has_constant_bricks;
  };
  const Vol volumes[] = {
      {"blob on a step, anisotropic, 21x18x29", make_volume({21, 18, 29}, {0.011f, 0.008f, 0.013f}, blob_on_step), true},
      {"ramp blob, 9x2x17", make_volume({9, 2, 17}, {0.02f, 0.03f, 0.01f}, ramp_blob), true},
      {"ramp blob, 1x9x17", make_volume({1, 9, 17}, {0.02f, 0.03f, 0.01f}, ramp_blob_x0), true},
      {"plume:24", make_procedural("plume:24", 1), false},
  };
  struct Case {
    const char* name;
    void (*apply)(RenderSettings&);
  };
  const Case cases[] = {
      {"report composite", [](RenderSettings&) {}},
      {"report backward, shadow rays", [](RenderSettings& s) { s.composite = Composite::backward; s.shadows = Shadows::rays; }},
      {"report light volume", [](RenderSettings& s) { s.shadows = Shadows::volume; s.light_volume_max_dim = 9; }},
      {"tf gradient opacity, clipped",
       [](RenderSettings& s) {
         s.classifier = Classifier::tf;
         s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("viridis", std::string_view("0:0,0.2:0.1,1:0.7")));
         s.gradient_opacity = true;
         s.clips = {{0, 0.15f, 0.3f}, {2, 0.06f, 0.2f}};
       }},
      {"mip", [](RenderSettings& s) { s.blend = Blend::mip; }},
      {"isosurface, shadow rays", [](RenderSettings& s) { s.blend = Blend::isosurface; s.iso_value = 0.3f; s.shadows = Shadows::rays; }},
  };
  for (const Vol& vol : volumes)
    for (const Case& c : cases)
      for (GradientStorage g : {GradientStorage::stored, GradientStorage::on_the_fly})
        for (Interp interp : {Interp::nearest, Interp::trilinear}) {
          RenderSettings s = small_view_settings(g, interp);
          c.apply(s);
          const Camera cam = make_camera(s.camera, vol.v, s.width, s.height);
          INFO(vol.name << ", " << c.name << ", " << mode_name(g) << ", " << mode_name(interp));
          s.storage = Storage::dense;
          DeviceBackend dense(ctx);
          dense.prepare(vol.v, s);
          const Image a = dense.render(s, cam).rgba;
          s.storage = Storage::bricks;
          DeviceBackend bricks(ctx);
          bricks.prepare(vol.v, s);
          REQUIRE(bricks.volume().storage() == Storage::bricks);
          if (vol.has_constant_bricks) CHECK(bricks.volume().occupied_bricks() < bricks.volume().brick_count());
          CHECK(bricks.max_gradient_norm() == dense.max_gradient_norm());
          const Image b = bricks.render(s, cam).rgba;
          if (interp == Interp::nearest)
            CHECK(same_bytes(a, b));
          else
            CHECK(max_abs_diff(a, b) <= 1e-6);
          if (g == GradientStorage::stored && interp == Interp::trilinear) {
            if (s.clips.empty()) CHECK(test::channel_sum(b) > 0.0);
            const ImageDiff d = compare_images(test::render_reference(vol.v, s, cam), b);
            INFO("bricks vs reference: max " << d.max_abs_error << " frac>1/255 " << d.frac_over_1_255);
            CHECK(within(d, app::compare_tolerance(s)));
          }
        }
}

TEST_CASE("a volume of constant bricks only, of a non-zero value, renders as dense does", "[device][bricks]") {
  const Volume v = make_volume({17, 9, 25}, {0.01f, 0.02f, 0.01f}, [](int, int, int) { return 0.4f; });
  const cl::Context& ctx = test::device_context();
  for (GradientStorage g : {GradientStorage::stored, GradientStorage::on_the_fly}) {
    RenderSettings s = test::buffer_fetch_settings();
    s.width = s.height = 12;
    s.gradients = g;
    s.shadows = Shadows::rays;
    const Camera cam = make_camera(s.camera, v, s.width, s.height);
    s.storage = Storage::bricks;
    DeviceBackend bricks(ctx);
    bricks.prepare(v, s);
    CHECK(bricks.volume().occupied_bricks() == 0);
    const Image b = bricks.render(s, cam).rgba;
    CHECK(test::channel_sum(b) > 0.0);
    s.storage = Storage::dense;
    CHECK(same_bytes(test::render_device(ctx, v, s, cam), b));
  }
}

TEST_CASE("an atlas split into pages renders the same bytes as one buffer; too many pages are refused", "[device][bricks]") {
  const cl::Context& ctx = test::device_context();
  const Volume volumes[] = {make_volume({21, 18, 29}, {0.011f, 0.008f, 0.013f}, blob_on_step),
                            make_procedural("plume:24", 1)};
  // Every brick stored: 4x4x4 bricks of noise that is nowhere constant.
  const Volume noise = make_volume({33, 33, 33}, glm::vec3(0.01f), [](int i, int j, int k) {
    return 0.5f + 0.4f * std::sin(0.9f * float(i) + 1.7f * float(j) + 2.3f * float(k));
  });
  for (const Volume& v : volumes)
    for (GradientStorage g : {GradientStorage::stored, GradientStorage::on_the_fly})
      for (Interp interp : {Interp::nearest, Interp::trilinear})
        for (Shadows shadows : {Shadows::none, Shadows::rays, Shadows::volume}) {
          RenderSettings s = small_view_settings(g, interp);
          s.shadows = shadows;
          s.light_volume_max_dim = 9;
          s.storage = Storage::bricks;
          const Camera cam = make_camera(s.camera, v, s.width, s.height);
          INFO(v.source.name << " " << v.dims.x << "x" << v.dims.y << "x" << v.dims.z << ", " << mode_name(g) << ", "
                             << mode_name(interp) << ", shadows " << mode_name(shadows));
          DeviceBackend one(ctx);
          one.prepare(v, s);
          REQUIRE(one.volume().brick_layout().pages == 0);
          // Pages of 4 slots: a page of 2^2 slots is the most that fits 4.5 slots' bytes.
          const size_t slot_bytes = one.volume().brick_layout().slot_floats() * sizeof(float);
          DeviceBackend paged(ctx);
          paged.set_max_buffer_bytes(slot_bytes * 9 / 2);
          paged.prepare(v, s);
          const BrickLayout& l = paged.volume().brick_layout();
          REQUIRE(l.page_shift == 2);
          CHECK(l.pages == (one.volume().occupied_bricks() + 3) / 4);
          REQUIRE(l.pages >= 2);
          CHECK(paged.volume().brick_pages().size() == l.pages);
          CHECK(paged.volume().device_bytes() ==
                l.atlas_offset * sizeof(float) + one.volume().occupied_bricks() * slot_bytes);
          CHECK(paged.max_gradient_norm() == one.max_gradient_norm());
          const Image a = one.render(s, cam).rgba, b = paged.render(s, cam).rgba;
          CHECK(test::channel_sum(a) > 0.0);
          CHECK(same_bytes(a, b));
        }
  // 64 slots in pages of one: more than the kernels' VR_BRICK_MAX_PAGES buffers.
  RenderSettings s = test::buffer_fetch_settings();
  s.storage = Storage::bricks;
  s.gradients = GradientStorage::stored;
  DeviceBackend paged(ctx);
  paged.set_max_buffer_bytes(9 * 9 * 9 * 4 * sizeof(float));
  try {
    paged.prepare(noise, s);
    FAIL("no error for 64 atlas pages");
  } catch (const cl::DeviceLimitError& e) {
    CHECK(std::string(e.what()).find("needs 64 atlas buffers") != std::string::npos);
  }
}

TEST_CASE("bricks with a 3-D image fetch asked for are refused; auto fetch reads the buffer", "[device][bricks]") {
  const Volume v = make_procedural("sphere:12", 1);
  const cl::Context& ctx = test::device_context();
  CHECK_THROWS_AS(DeviceVolume(ctx, v, GradientStorage::stored, DensityFetch::image, 0, Storage::bricks), InputError);
  const DeviceVolume dv(ctx, v, GradientStorage::stored, DensityFetch::automatic, 0, Storage::bricks);
  CHECK(dv.density_fetch() == DensityFetch::buffer);
  CHECK(dv.storage() == Storage::bricks);
  CHECK(dv.device_bytes() == dv.brick_layout().bytes());
  CHECK_THROWS_AS(dv.density(), std::logic_error);
}

TEST_CASE("storage option on the command line and in scene files; info and bench report the layout", "[device][bricks][cli]") {
  test::TempDir dir;
  const std::string out = dir / "r.png";
  // The image fetch combination and an unknown value: exit 2, one line, no output.
  auto r = test::run_volrender("render --procedural sphere:12 --width 8 --height 8 --storage bricks --density-fetch image --out " + out);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--storage bricks and --density-fetch image") != std::string::npos);
  CHECK(!std::filesystem::exists(out));
  r = test::run_volrender("render --procedural sphere:12 --width 8 --height 8 --storage sparse --out " + out);
  CHECK(r.exit_code == 2);
  CHECK(!std::filesystem::exists(out));
  // A scene key like every flag.
  const std::string scene = dir / "s.json";
  {
    std::ofstream f(scene);
    f << R"({"procedural": "plume:24", "storage": "bricks", "density-fetch": "image", "width": 8, "height": 8})";
  }
  r = test::run_volrender("render --scene " + scene + " --out " + out);
  CHECK(r.exit_code == 2);
  r = test::run_volrender("render --scene " + scene + " --density-fetch buffer --out " + out);
  CHECK(r.exit_code == 0);
  CHECK(std::filesystem::exists(out));
  // info: the layout used and its device bytes, with the dense figure beside it.
  r = test::run_volrender("info --procedural sphere:32 --storage bricks");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("storage: bricks\n") != std::string::npos);
  CHECK(r.out.find("device_bytes: ") != std::string::npos);
  CHECK(r.out.find("dense_device_bytes: 655360\n") != std::string::npos);  // 32^3 x 20 bytes
  r = test::run_volrender("info --procedural sphere:32 --storage dense");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("storage: dense\ngradients: stored\ndevice_bytes: 655360\n") != std::string::npos);
  // bench: the same in its JSON.
  const std::string json = dir / "b.json";
  r = test::run_volrender("bench --procedural plume:24 --width 8 --height 8 --runs 1 --warmup 0 --no-reference --storage bricks --json " + json);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("storage: bricks, ") != std::string::npos);
  const std::string text = test::read_text(json);
  CHECK(text.find("\"storage\": \"bricks\"") != std::string::npos);
  CHECK(text.find("\"occupied\"") != std::string::npos);
}
