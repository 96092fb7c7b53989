// Participating media (--classifier media, docs/media.md): closed forms on a homogeneous slab
// for the device and the reference alike (transmittance per channel, emission with and without
// extinction, head-on single scattering of a directional light with the Henyey-Greenstein phase,
// through shadow rays and the light volume), the phase function's normalisation on both sides,
// device against reference in every media mode with skipping that changes no bit, and the bad
// input that is refused with one line.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <cstring>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "device_fixture.h"
#include "image/compare.h"
#include "reference/raymarch.h"
#include "run_cli.h"
#include "temp_dir.h"
#include "volume/procedural.h"
#include "volume/volume.h"

using namespace vr;
using vr::test::line_count;
using vr::test::run_volrender;

namespace {

// An n^3 volume of constant density: in normalised world units the unit cube [0, 1]^3. With an
// `emission` value it carries a constant channel "heat" too.
Volume slab(float density, float emission = -1.0f, int n = 8) {
  Volume v;
  v.dims = {n, n, n};
  v.density.assign(v.voxel_count(), density);
  v.source.file_spacing = {1.0, 1.0, 1.0};
  place_in_world(v, WorldUnits::normalized);
  if (emission >= 0.0f) v.channels.push_back({"heat", std::vector<float>(v.voxel_count(), emission), {}});
  return v;
}

// Orthographic rays along +z through the middle of the cube: each crosses it from z = 0 to 1. The
// step 1/64.5 keeps the sample count away from a rounding edge: 65 samples, 65 dt of medium.
RenderSettings slab_settings() {
  RenderSettings s = test::buffer_fetch_settings();
  s.classifier = Classifier::media;
  s.width = s.height = 4;
  s.camera.projection = Projection::orthographic;
  s.camera.ortho_height = 0.5f;
  s.dt = 1.0f / 64.5f;
  s.early_termination = 1.0f;
  s.ambient = 0.0f;
  s.media.absorb = glm::vec3(0.0f);
  s.media.scatter = glm::vec3(0.0f);
  return s;
}
constexpr double kSlabLength = 65.0 / 64.5;  // samples x dt

// The centre pixel's premultiplied RGBA on the device and the reference.
struct Both {
  glm::vec4 device, reference;
};
Both render_both(const Volume& v, const RenderSettings& s) {
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  const Image d = test::render_device(test::device_context(), v, s, cam);
  const Image r = test::render_reference(v, s, cam);
  return {d.at(s.width / 2, s.height / 2), r.at(s.width / 2, s.height / 2)};
}

void check_pixel(const glm::vec4& got, const glm::dvec3& colour, double alpha, double rel) {
  for (int c = 0; c < 3; ++c) CHECK(got[c] == Approx(colour[c]).epsilon(rel).margin(1e-6));
  CHECK(got.w == Approx(alpha).epsilon(rel).margin(1e-6));
}

}  // namespace

TEST_CASE("media: a homogeneous slab transmits exp(-sigma_t L) per channel", "[device][media]") {
  RenderSettings s = slab_settings();
  s.media.absorb = {0.5f, 1.0f, 2.0f};
  s.media.scatter = {0.0f, 0.0f, 0.0f};
  const double rho = 0.8;
  const glm::dvec3 T = glm::exp(-rho * glm::dvec3(s.media.absorb) * kSlabLength);
  const Both p = render_both(slab(float(rho)), s);
  for (const glm::vec4& got : {p.device, p.reference}) check_pixel(got, glm::dvec3(0.0), 1.0 - (T.x + T.y + T.z) / 3.0, 1e-5);
}

TEST_CASE("media: an emitting slab gives e (1 - exp(-sigma_t L)) / sigma_t, and e L without extinction", "[device][media]") {
  RenderSettings s = slab_settings();
  s.media.emission = "heat";
  s.media.emission_map = "gray";  // white at t = 1
  s.media.emission_range = {0.0f, 2.0f};
  s.media.emission_scale = 3.0f;
  const double e = 3.0;  // scale x t, t = 2 / 2 (the channel's value at the range's top)
  SECTION("no extinction: the channel emits where the density is 0, which skipping must not leap over") {
    const Both p = render_both(slab(0.0f, 2.0f), s);
    for (const glm::vec4& got : {p.device, p.reference}) check_pixel(got, glm::dvec3(e * kSlabLength), 0.0, 1e-5);
  }
  SECTION("absorbing") {
    s.media.absorb = {0.5f, 1.0f, 4.0f};
    const double rho = 0.6;
    const glm::dvec3 sigma = rho * glm::dvec3(s.media.absorb);
    const glm::dvec3 T = glm::exp(-sigma * kSlabLength);
    const Both p = render_both(slab(float(rho), 2.0f), s);
    for (const glm::vec4& got : {p.device, p.reference})
      check_pixel(got, e * (1.0 - T) / sigma, 1.0 - (T.x + T.y + T.z) / 3.0, 1e-5);
  }
  SECTION("half the range: t = 1/2") {
    const Both p = render_both(slab(0.0f, 1.0f), s);
    // gray at t = 1/2 is the colormap's mid-grey, linear: the same on both sides, t x scale x it.
    CHECK(p.device.x == Approx(p.reference.x).epsilon(1e-4));
    CHECK(p.device.x <= 0.5 * e * kSlabLength * (1.0 + 1e-6));  // t = 1/2, a colour of at most 1
    CHECK(p.device.x > 0.0);
  }
}

TEST_CASE("media: head-on single scattering of a directional light through a slab, with the HG phase", "[device][media]") {
  // The light arrives along the view direction from behind the slab (L = +z, the ray's d), so
  // every sample scatters at theta = 0: L_out = sigma_s * 4 pi p(1) * exp(-sigma_t * 1) * 1 per
  // channel, the same for every depth (light and view attenuation add up to the slab's length).
  RenderSettings s = slab_settings();
  s.light_direction = glm::vec3(0.0f, 0.0f, 1.0f);
  // 1/256 each: rusticl 22.3 on llvmpipe returned wrong images for dt = shadow_dt = 1/512 (about 260 000
  // shadow samples a pixel; PoCL did not), an observation left in issue 26's notes.
  s.dt = s.shadow_dt = 1.0f / 256.0f;
  // Coloured absorption: each channel's light is attenuated by its own extinction.
  const double rho = 0.5, scatter = 1.2;
  const glm::dvec3 absorb(0.2, 0.6, 1.4);
  s.media.scatter = glm::vec3(float(scatter));
  s.media.absorb = glm::vec3(absorb);
  const glm::dvec3 sigma_t = rho * (scatter + absorb);
  const Volume v = slab(float(rho));
  for (const Shadows shadows : {Shadows::rays, Shadows::volume}) {
    s.shadows = shadows;
    s.light_volume_max_dim = 64;
    double isotropic = 0.0;
    for (const float g : {0.0f, 0.5f, -0.3f}) {
      s.media.phase_g = g;
      const double phase = (1.0 + g) / ((1.0 - g) * (1.0 - g));  // 4 pi HG at cos = 1
      const glm::dvec3 expected = rho * scatter * phase * glm::exp(-sigma_t);
      INFO(mode_name(shadows) << ", g = " << g);
      const Both p = render_both(v, s);
      // The discretisation of a step a side (dt = shadow_dt = 1/256, sigma_t <= 1.3): < 2 %.
      for (const glm::vec4& got : {p.device, p.reference})
        for (int c = 0; c < 3; ++c) CHECK(got[c] == Approx(expected[c]).epsilon(0.02));
      CHECK(p.device.x == Approx(p.reference.x).epsilon(1e-4));
      if (g == 0.0f) isotropic = p.device.x;
      // The phase alone scales the image: every sample sees the same angle.
      CHECK(p.device.x / isotropic == Approx(phase).epsilon(1e-4));
    }
  }
}

TEST_CASE("media: the Henyey-Greenstein phase integrates to 1 over the sphere, device and reference", "[device][media][stage]") {
  const cl::Context& ctx = test::device_context();
  const cl::Program program(ctx, test::test_entry_files());
  cl::Kernel k(program, "stage_hg_phase");
  constexpr int n = 2001;  // cosines -1 .. 1, Simpson's rule
  for (const float g : {-0.9f, -0.5f, 0.0f, 0.3f, 0.8f}) {
    std::vector<cl_float2> in(n);
    for (int i = 0; i < n; ++i) in[size_t(i)] = {{g, -1.0f + 2.0f * float(i) / float(n - 1)}};
    cl::Buffer in_buf(ctx, n * sizeof(cl_float2)), out_buf(ctx, n * sizeof(float));
    in_buf.write(ctx, in.data(), n * sizeof(cl_float2));
    k.set_arg(0, in_buf);
    k.set_arg(1, out_buf);
    const size_t global = n;
    k.launch(ctx, 1, &global, nullptr);
    std::vector<float> device(n);
    out_buf.read(ctx, device.data(), n * sizeof(float));
    double integral_device = 0, integral_reference = 0;
    for (int i = 0; i < n; ++i) {
      const double w = (i == 0 || i == n - 1) ? 1.0 : (i % 2 ? 4.0 : 2.0);
      const double reference = reference::henyey_greenstein(g, in[size_t(i)].s[1]);
      CHECK(device[size_t(i)] == Approx(4.0 * M_PI * reference).epsilon(1e-5));
      integral_device += w * device[size_t(i)] / (4.0 * M_PI);
      integral_reference += w * reference;
    }
    // Over the sphere: 2 pi times the integral over cos theta, with Simpson's h/3, h = 2/(n-1).
    const double h = 2.0 / (n - 1);
    INFO("g = " << g);
    CHECK(2.0 * M_PI * integral_device * h / 3.0 == Approx(1.0).epsilon(1e-4));
    CHECK(2.0 * M_PI * integral_reference * h / 3.0 == Approx(1.0).epsilon(1e-4));
  }
}

namespace {
// A volume with structure in density, an emitting channel that reaches beyond the density (so
// skipping must keep cells that only emit) and a colour.
Volume smoke_with_channels() {
  Volume v = make_procedural("marschner-lobb:20", 1);
  const size_t n = v.voxel_count();
  Channel heat{"temperature", std::vector<float>(n), {}};
  v.color.resize(n);
  for (int k = 0; k < v.dims.z; ++k)
    for (int j = 0; j < v.dims.y; ++j)
      for (int i = 0; i < v.dims.x; ++i) {
        const size_t idx = v.index(i, j, k);
        const float x = float(i) / float(v.dims.x - 1), y = float(j) / float(v.dims.y - 1);
        // Hot in a column, and zero density in its lower corner: an emitter in empty space.
        heat.values[idx] = 1500.0f * std::exp(-8.0f * ((x - 0.4f) * (x - 0.4f) + (y - 0.3f) * (y - 0.3f)));
        if (i < 4 && j < 4) v.density[idx] = 0.0f;
        v.color[idx] = {0.4f + 0.6f * x, 0.7f, 1.0f - 0.5f * y};
      }
  v.channels.push_back(std::move(heat));
  return v;
}
}  // namespace

TEST_CASE("media renders match the reference in every mode; skipping changes no bit", "[device][media]") {
  const Volume v = smoke_with_channels();
  Volume plain = v;  // for bricks: the density alone
  plain.channels.clear();
  plain.color.clear();
  struct Mode {
    const char* name;
    void (*set)(RenderSettings&);
    bool channels;
  };
  const Mode modes[] = {
      {"no shadows", [](RenderSettings&) {}, true},
      {"shadow rays, point light", [](RenderSettings& s) { s.shadows = Shadows::rays; }, true},
      {"shadow rays, directional, forward phase",
       [](RenderSettings& s) { s.shadows = Shadows::rays, s.light_direction = glm::vec3(0.3f, 1.0f, -0.4f), s.media.phase_g = 0.6f; },
       true},
      {"light volume, directional", [](RenderSettings& s) { s.shadows = Shadows::volume, s.light_volume_max_dim = 12, s.light_direction = glm::vec3(-1.0f, 0.5f, 0.2f); }, true},
      {"light volume, point light, back scattering", [](RenderSettings& s) { s.shadows = Shadows::volume, s.media.phase_g = -0.5f; }, true},
      {"emission blackbody, no scattering", [](RenderSettings& s) { s.media.scatter = glm::vec3(0.0f), s.media.emission = "temperature", s.media.emission_range = {300.0f, 1500.0f}; }, true},
      {"emission inferno, shadow rays", [](RenderSettings& s) { s.shadows = Shadows::rays, s.media.emission = "temperature", s.media.emission_range = {100.0f, 1200.0f}, s.media.emission_map = "inferno", s.media.emission_scale = 4.0f; }, true},
      {"backward, coloured extinction", [](RenderSettings& s) { s.composite = Composite::backward, s.media.absorb = {2.0f, 0.5f, 0.1f}; }, true},
      {"nearest, jitter, early termination", [](RenderSettings& s) { s.interp = Interp::nearest, s.jitter = true, s.frame_index = 3, s.early_termination = 0.8f, s.media.emission = "temperature"; }, true},
      {"clipped, headlight, ambient", [](RenderSettings& s) { s.clips = {{0, 0.2f, 0.8f}}, s.headlight = true, s.ambient = 0.3f; }, true},
      {"bricks (density only)", [](RenderSettings& s) { s.storage = Storage::bricks, s.shadows = Shadows::rays; }, false},
  };
  for (const Mode& m : modes) {
    RenderSettings s = test::buffer_fetch_settings();
    s.classifier = Classifier::media;
    s.width = 36;
    s.height = 30;
    s.dt = 0.01f;
    s.shadow_dt = 0.03f;
    s.camera.azimuth = 30.0f;
    s.camera.elevation = 20.0f;
    s.light_offset = {2.0f, 3.0f, 0.0f};
    s.media.absorb = glm::vec3(2.0f);
    s.media.scatter = glm::vec3(6.0f);
    m.set(s);
    INFO(m.name);
    const Volume& vol = m.channels ? v : plain;
    const Camera cam = make_camera(s.camera, vol, s.width, s.height);
    const Image device = test::render_device(test::device_context(), vol, s, cam);
    const Image reference = test::render_reference(vol, s, cam);
    const ImageDiff d = compare_images(reference, device);
    INFO("max error " << d.max_abs_error << ", mean " << d.mean_abs_error << ", over 1/255 " << d.frac_over_1_255);
    CHECK(test::channel_sum(reference) > 1.0);
    if (s.interp == Interp::nearest) {
      CHECK(d.frac_over_1_255 < 0.01);  // a sample between two voxels may round to either
      CHECK(d.mean_abs_error < 1e-3);
    } else {
      CHECK(d.max_abs_error < 1.0 / 255.0);
    }
    RenderSettings no_skip = s;
    no_skip.empty_space_skipping = false;
    const Image full = test::render_device(test::device_context(), vol, no_skip, cam);
    CHECK(std::memcmp(full.pixels.data(), device.pixels.data(), device.pixels.size() * sizeof(glm::vec4)) == 0);
  }
}

TEST_CASE("media: the colour tints the scattering, emission adds light, shadows darken", "[device][media]") {
  const Volume v = smoke_with_channels();
  RenderSettings s = test::buffer_fetch_settings();
  s.classifier = Classifier::media;
  s.width = s.height = 24;
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  auto total = [&](const RenderSettings& settings, int c) {
    const Image img = test::render_device(test::device_context(), v, settings, cam);
    double sum = 0;
    for (const glm::vec4& p : img.pixels) sum += p[c];
    return sum;
  };
  Volume untinted = v;
  untinted.color.clear();
  const Image plain = test::render_device(test::device_context(), untinted, s, cam);
  double plain_red = 0;
  for (const glm::vec4& p : plain.pixels) plain_red += p.x;
  CHECK(total(s, 0) < plain_red);  // the tint's red is below 1 everywhere
  RenderSettings emitting = s;
  emitting.media.emission = "temperature";
  emitting.media.emission_range = {200.0f, 1500.0f};
  CHECK(total(emitting, 0) > total(s, 0));
  RenderSettings shadowed = s;
  shadowed.shadows = Shadows::rays;
  CHECK(total(shadowed, 1) < total(s, 1));
}

TEST_CASE("media: bad input exits 2 with one line and writes nothing", "[cli][media]") {
  const test::TempDir dir;
  const std::string out = (dir.path / "m.png").string();
  const std::string base = "render --procedural sphere:8 --width 8 --height 8 --classifier media --out " + out + " ";
  const std::pair<const char*, const char*> cases[] = {
      {"--phase-g 1", "--phase-g must be in (-1, 1)"},
      {"--phase-g -1.5", "--phase-g must be in (-1, 1)"},
      {"--absorb -1,0,0", "--absorb and --scatter must be non-negative"},
      {"--scatter 0,nan,0", "'nan' is not a finite number"},
      {"--emission heat", "--emission heat: the volume has no such channel (its channels: none)"},
      {"--emission-range 1,0", "--emission-range LO,HI needs LO < HI"},
      {"--emission-range 2,2", "--emission-range LO,HI needs LO < HI"},
      {"--emission-map nope", "--emission-map nope: expected blackbody or a colormap preset"},
      {"--blackbody-kelvin 0,2000", "--blackbody-kelvin K0,K1 must be positive"},
      {"--emission-scale -1", "--emission-scale must be non-negative"},
      {"--blend mip", "--classifier media needs --blend composite"},
      {"--colormap viridis", "--classifier media takes no --tf, --colormap or --opacity-points"},
      {"--preintegrate", "--preintegrate needs --classifier tf"},
      {"--light-dir 0,0,0", "--light-dir must be a non-zero vector"},
      {"--light-dir 1,0,0 --headlight", "--light-dir excludes --light and --headlight"},
  };
  for (const auto& [flags, message] : cases) {
    const auto r = run_volrender(base + flags);
    INFO(flags << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(message) != std::string::npos);
    CHECK(!std::filesystem::exists(out));
  }
}

TEST_CASE("media matches OpenVDB's vdb_render where the models overlap (mean difference <= 0.02)", "[device][cli][media][vdb]") {
  // docs/media.md: the default scene's smoke as a .vdb with voxel size 1, the same camera,
  // directional light, coefficients per voxel and steps; vdb_render's shadow gain 0 and cutoff
  // near 0. scripts/media_compare.sh does the same at 512x512 with timings.
  REQUIRE(std::system("command -v vdb_render >/dev/null") == 0);  // scripts/setup.sh --test installs it
  const test::TempDir dir;
  const std::string vdb = dir / "plume.vdb", ours = dir / "ours.pfm", theirs = dir / "theirs.exr";
  REQUIRE(run_volrender("convert '" VOLRENDER_SOURCE_DIR "/data/smoke_plume.nrrd' " + vdb).exit_code == 0);
  const auto r = run_volrender("render --volume " + vdb + " --world physical --classifier media --absorb 0.1,0.1,0.1 "
                               "--scatter 1.5,1.5,1.5 --ambient 0 --light-dir 0.3,0.3,0 --light-color 0.7,0.7,0.7 "
                               "--shadows rays --dt 1 --shadow-dt 3 --early-termination 1 --camera-pos 48,72,-200 "
                               "--look-at 48,72,48 --fov 40 --width 64 --height 64 --quiet --out " + ours);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string cmd = "vdb_render " + vdb + " " + theirs + " -res 64x64 -translate 48,72,-200 -lookat 48,72,48 "
                          "-fov 40 -absorb 0.1,0.1,0.1 -scatter 1.5,1.5,1.5 -gain 0 -cutoff 1e-6 "
                          "-light 0.3,0.3,0,0.7,0.7,0.7 -step 1 -shadowstep 3 -cpus 1 >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto d = run_volrender("diff " + ours + " " + theirs);
  INFO(d.out << d.err);
  REQUIRE(d.exit_code == 0);
  const auto at = d.out.find("mean_abs_error: ");
  REQUIRE(at != std::string::npos);
  const double mean = std::stod(d.out.substr(at + 16));
  CHECK(mean <= 0.02);
  CHECK(mean > 0.0);  // two renderers, two step placements: equal bits would mean one ran twice
}
