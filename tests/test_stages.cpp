// Stage tests: each stage of the ray march run alone on the device through a test-entry kernel
// (kernels/test_entry.cl) and compared with the reference's function on chosen inputs, on an
// anisotropic volume with a non-zero origin: trilinear and nearest sampling, stored and
// on-the-fly gradients, the TF table lookup, shadow transmittance (also through an empty clip
// box), the report's classifier and the ray-box intersection with axis-parallel rays; and the ray
// march's three stages (march_composite, march_projection, march_isosurface) on single rays.
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "compare.h"
#include "device_fixture.h"
#include "reference/gradient.h"
#include "reference/raymarch.h"
#include "render/device_volume.h"
#include "render/lut.h"
#include "render/params.h"
#include "render/raymarch_program.h"
#include "scene/transfer_function.h"

using namespace vr;

namespace {

// 7x5x4 random densities, spacing (0.3, 0.7, 1.1), origin (-2, 1, 0.5), physical world: every
// axis has its own spacing, so a wrong axis or a dropped origin changes the result.
Volume anisotropic_volume() {
  Volume v;
  v.dims = {7, 5, 4};
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  v.density.resize(v.voxel_count());
  for (float& d : v.density) d = u(rng);
  v.source.file_spacing = {0.3, 0.7, 1.1};
  v.source.file_origin = {-2.0, 1.0, 0.5};
  place_in_world(v, WorldUnits::physical);
  return v;
}

// The Phong exponents are program defines (render/params.h mode_defines): the classifier test uses these.
constexpr int kShininess = 7;  // odd, so every bit of the repeated squaring counts

const cl::Program& stage_program() {
  static const cl::Program p(test::device_context(), test::test_entry_files(),
                             {{"VR_SHININESS", std::to_string(kShininess)}});
  return p;
}

template <typename T>
cl::Buffer upload(const std::vector<T>& data, cl_mem_flags flags = CL_MEM_READ_ONLY) {
  const auto& ctx = test::device_context();
  cl::Buffer b(ctx, data.size() * sizeof(T), flags);
  b.write(ctx, data.data(), data.size() * sizeof(T));
  return b;
}

template <typename T>
std::vector<T> run(cl::Kernel& k, size_t n, cl_uint out_arg, size_t out_per_item) {
  const auto& ctx = test::device_context();
  std::vector<T> out(n * out_per_item);
  cl::Buffer b(ctx, out.size() * sizeof(T), CL_MEM_WRITE_ONLY);
  k.set_arg(out_arg, b);
  k.launch(ctx, 1, &n, nullptr);
  b.read(ctx, out.data(), out.size() * sizeof(T));
  return out;
}

// Points inside the box and up to 10 % beyond each face (the clamp), plus the 8 corners.
std::vector<glm::vec4> points_in(const Volume& v, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.1f, 1.1f);
  std::vector<glm::vec4> pts;
  for (int c = 0; c < 8; ++c)
    pts.emplace_back(glm::mix(v.box_min(), v.box_max(), glm::vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1)), 0.0f);
  for (int i = 0; i < n; ++i) pts.emplace_back(v.box_min() + glm::vec3(u(rng), u(rng), u(rng)) * v.box_size(), 0.0f);
  return pts;
}

struct Fixture {
  Volume volume = anisotropic_volume();
  std::vector<glm::vec4> gradients = reference::central_difference_gradient(volume);
  DeviceVolume device{test::device_context(), volume, GradientStorage::stored, DensityFetch::buffer};
  reference::SampledVolume sampled{volume, gradients, reference::max_gradient_norm(gradients)};
  cl::Buffer params(const RenderSettings& s) const {
    const Camera cam = make_camera(s.camera, volume, 8, 8);
    const gpu::RenderParams p = make_render_params(s, cam, device.desc());
    return upload(std::vector<gpu::RenderParams>{p});
  }
};

}  // namespace

TEST_CASE("stage: trilinear and nearest samples and gradients match the reference", "[device][stage]") {
  Fixture f;
  const RenderSettings s;
  const auto pts = points_in(f.volume, 400, 1);
  cl::Kernel k(stage_program(), "stage_sample");
  const cl::Buffer params = f.params(s), points = upload(pts);
  k.set_arg(0, f.device.density());
  k.set_arg(1, f.device.gradient_density());
  k.set_arg(2, params);
  k.set_arg(3, points);
  const auto out = run<glm::vec4>(k, pts.size(), 4, 4);
  size_t bad = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const glm::vec3 p(pts[i]);
    const glm::vec4 nearest = reference::sample_nearest(f.sampled, p);
    const glm::vec3 g = glm::vec3(reference::sample_trilinear_gradient(f.sampled, p));
    const float want[] = {reference::sample_trilinear(f.sampled, p), nearest.w, g.x, g.y, g.z, g.x, g.y, g.z,
                          nearest.x, nearest.y, nearest.z};
    const float got[] = {out[4 * i].x,     out[4 * i].y,     out[4 * i + 1].x, out[4 * i + 1].y,
                         out[4 * i + 1].z, out[4 * i + 2].x, out[4 * i + 2].y, out[4 * i + 2].z,
                         out[4 * i + 3].x, out[4 * i + 3].y, out[4 * i + 3].z};
    for (int c = 0; c < 11; ++c)
      if (!test::near(want[c], got[c], 2e-6, 1e-5)) {
        if (bad++ < 8) UNSCOPED_INFO("point " << i << " value " << c << ": reference " << want[c] << ", device " << got[c]);
      }
  }
  CHECK(bad == 0);
}

TEST_CASE("stage: the TF table lookup equals the reference TF where its knots are table entries", "[device][stage][tf]") {
  // Knots at multiples of 1/8 and a 9-entry table: the table's linear interpolation is the TF.
  TransferFunction tf;
  tf.colors = {{0.0f, {0.0f, 0.2f, 1.0f}}, {0.5f, {1.0f, 0.0f, 0.3f}}, {0.875f, {0.1f, 1.0f, 0.0f}}};
  tf.opacity = {{0.0f, 0.0f}, {0.25f, 0.8f}, {0.625f, 0.1f}, {1.0f, 0.5f}};
  const int size = 9;
  const std::vector<glm::vec4> lut = bake_lut(tf, size);
  std::vector<float> x = {-0.5f, 0.0f, 0.125f, 0.3f, 0.5f, 0.99f, 1.0f, 1.5f, std::nanf("")};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int i = 0; i < 200; ++i) x.push_back(u(rng));
  cl::Kernel k(stage_program(), "stage_tf_lookup");
  const cl::Buffer table = upload(lut), xs = upload(x);
  k.set_arg(0, table);
  k.set_arg(1, cl_int(size));
  k.set_arg(2, xs);
  const auto out = run<glm::vec4>(k, x.size(), 3, 1);
  size_t bad = 0;
  for (size_t i = 0; i < x.size(); ++i)
    for (int c = 0; c < 4; ++c) {
      const float want = reference::tf_evaluate(tf, x[i])[c];
      if (!test::near(want, out[i][c], 1e-6, 1e-6) && bad++ < 8)
        UNSCOPED_INFO("density " << x[i] << " channel " << c << ": TF " << want << ", device table " << out[i][c]);
    }
  CHECK(bad == 0);
}

TEST_CASE("stage: shadow transmittance matches the reference, and an empty clip box casts none", "[device][stage][shadow]") {
  Fixture f;
  RenderSettings s;
  s.shadow_dt = 0.173f;
  s.kappa = 1.7f;
  std::vector<glm::vec4> pts;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.02f, 0.98f);
  for (int i = 0; i < 200; ++i) pts.emplace_back(f.volume.box_min() + glm::vec3(u(rng), u(rng), u(rng)) * f.volume.box_size(), 0.0f);
  const cl::Buffer points = upload(pts);
  const glm::vec3 centre = 0.5f * (f.volume.box_min() + f.volume.box_max());
  struct Case {
    const char* what;
    glm::vec3 light;
    std::vector<ClipRange> clips;
    bool empty;
  };
  const Case cases[] = {{"light beyond +x", centre + glm::vec3(9.0f, 0.3f, -0.2f), {}, false},
                        {"light beyond -y -z", centre + glm::vec3(0.4f, -7.0f, -5.0f), {}, false},
                        {"light inside", centre + glm::vec3(0.1f, 0.2f, 0.3f), {}, false},
                        {"clipped to x < centre", centre + glm::vec3(9.0f, 0.3f, -0.2f), {{0, -5.0f, centre.x}}, false},
                        {"disjoint clips", centre + glm::vec3(9.0f, 0.3f, -0.2f), {{0, -5.0f, -1.5f}, {0, -1.0f, 5.0f}}, true},
                        {"clip beyond the box", centre + glm::vec3(0.4f, -7.0f, -5.0f), {{2, 10.0f, 11.0f}}, true}};
  for (const Case& c : cases) {
    INFO(c.what);
    s.light_position = c.light;
    s.clips = c.clips;
    cl::Kernel k(stage_program(), "stage_shadow");
    const cl::Buffer params = f.params(s);
    k.set_arg(0, f.device.density());
    k.set_arg(1, params);
    k.set_arg(2, points);
    const auto out = run<glm::vec2>(k, pts.size(), 3, 1);
    size_t bad = 0, shadowed = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      reference::SampleCounts counts;
      reference::SampledVolume v = f.sampled;
      v.counts = &counts;
      const float T = reference::shadow_transmittance(v, s, glm::vec3(pts[i]), c.light);
      shadowed += T < 0.999f;
      if (c.empty) {
        REQUIRE(out[i].x == 1.0f);  // no shadow through a box that is not there
        REQUIRE(out[i].y == 0.0f);
        REQUIRE(T == 1.0f);
        REQUIRE(counts.shadow == 0);
        continue;
      }
      if ((!test::near(T, out[i].x, 2e-6, 1e-5) || double(counts.shadow) != out[i].y) && bad++ < 8)
        UNSCOPED_INFO("point " << i << ": reference T " << T << " (" << counts.shadow << " samples), device "
                               << out[i].x << " (" << out[i].y << ")");
    }
    CHECK(bad == 0);
    if (!c.empty) CHECK(shadowed > pts.size() / 4);  // the rays do cross density (half the points lie beyond a clip)
  }
}

// A shadow ray stops once the light left is below exp(-VR_SHADOW_DEPTH_CUTOFF): through a constant
// density of 1 with kappa x step = 0.7 after ceil(9 / 0.7) = 13 samples (T = e^-9.1), where the box
// would give it 39; under media once the least attenuated channel's depth passes 9 (0.4 x step:
// after 23 samples; the largest channel's would stop at 11), device and reference alike.
TEST_CASE("stage: a shadow ray stops at the transmittance cutoff, on both sides", "[device][stage][shadow]") {
  Volume v;
  v.dims = {41, 3, 3};
  v.density.assign(v.voxel_count(), 1.0f);
  v.source.file_spacing = {1.0, 1.0, 1.0};
  place_in_world(v, WorldUnits::physical);
  const std::vector<glm::vec4> gradients = reference::central_difference_gradient(v);
  const DeviceVolume device(test::device_context(), v, GradientStorage::stored, DensityFetch::buffer);
  reference::SampledVolume sampled{v, gradients, reference::max_gradient_norm(gradients)};
  struct Case {
    const char* what;
    Classifier classifier;
    glm::vec3 absorb;
    double samples;
  };
  const Case cases[] = {{"report, kappa x step = 0.7", Classifier::report, {}, 13.0},
                        {"media, least extinction 0.4 x step", Classifier::media, {0.9f, 0.4f, 0.5f}, 23.0}};
  for (const Case& c : cases) {
    INFO(c.what);
    RenderSettings s;
    s.classifier = c.classifier;
    s.media.absorb = c.absorb;
    s.media.scatter = {};
    s.shadow_dt = 1.0f;
    s.kappa = 0.7f;
    const glm::vec3 light(1000.0f, 1.0f, 1.0f);  // along +x from the points, far beyond the box
    s.light_position = light;
    const Camera cam = make_camera(s.camera, v, 8, 8);
    const cl::Buffer params = upload(std::vector<gpu::RenderParams>{make_render_params(s, cam, device.desc())});
    // On the axis at x = 0.5 (box from 0 to 40): samples at 1.5, 2.5, ... 39.5 inside it.
    const std::vector<glm::vec4> pts = {{0.5f, 1.0f, 1.0f, 0.0f}};
    const cl::Buffer points = upload(pts);
    cl::Kernel k(stage_program(), "stage_shadow");
    k.set_arg(0, device.density());
    k.set_arg(1, params);
    k.set_arg(2, points);
    const auto out = run<glm::vec2>(k, 1, 3, 1);
    reference::SampleCounts counts;
    sampled.counts = &counts;
    if (c.classifier == Classifier::media) {
      CHECK(reference::shadow_optical_depth(sampled, s, glm::vec3(pts[0]), light) == Approx(c.samples).epsilon(1e-6));
    } else {
      CHECK(reference::shadow_transmittance(sampled, s, glm::vec3(pts[0]), light) == Approx(std::exp(-0.7 * 13)).epsilon(1e-5));
      CHECK(out[0].x == Approx(std::exp(-0.7 * 13)).epsilon(1e-5));
    }
    CHECK(double(counts.shadow) == c.samples);
    CHECK(double(out[0].y) == c.samples);
  }
}

TEST_CASE("stage: the report's classifier matches the reference", "[device][stage][classify]") {
  Fixture f;
  RenderSettings s;
  s.light_position = glm::vec3(4.0f, 6.0f, -3.0f);
  s.light_color = {0.9f, 0.8f, 0.7f};
  s.shininess = kShininess;
  s.ambient = 0.1f;
  std::vector<glm::vec4> in;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), pos(0.0f, 1.0f), rho(0.0f, 1.2f);
  const float g_max = f.sampled.max_gradient_norm;
  for (int i = 0; i < 300; ++i) {
    in.emplace_back(f.volume.box_min() + glm::vec3(pos(rng), pos(rng), pos(rng)) * f.volume.box_size(), 0.0f);
    in.emplace_back(glm::normalize(glm::vec3(u(rng), u(rng), u(rng) + 2.0f)), 0.0f);
    // Gradients up to the volume's largest norm, and a few without a usable normal.
    const glm::vec3 g = i % 25 == 0 ? glm::vec3(0.0f) : glm::vec3(u(rng), u(rng), u(rng)) * (0.57f * g_max);
    in.emplace_back(g, rho(rng) + 1e-3f);
  }
  const size_t n = in.size() / 3;
  const std::vector<glm::vec4> lut = make_device_lut(s);
  cl::Kernel k(stage_program(), "stage_classify_report");
  const cl::Buffer params = f.params(s), table = upload(lut), inputs = upload(in);
  k.set_arg(0, f.device.density());
  k.set_arg(1, table);
  k.set_arg(2, params);
  k.set_arg(3, inputs);
  const auto out = run<glm::vec4>(k, n, 4, 1);
  size_t bad = 0;
  for (size_t i = 0; i < n; ++i) {
    const glm::vec4 want = reference::classify_report(f.sampled, s, glm::vec3(in[3 * i]), glm::vec3(in[3 * i + 1]),
                                                      *s.light_position, in[3 * i + 2].w, glm::vec3(in[3 * i + 2]));
    for (int c = 0; c < 4; ++c)
      if (!test::near(want[c], out[i][c], 1e-6, 2e-5) && bad++ < 8)
        UNSCOPED_INFO("sample " << i << " channel " << c << ": reference " << want[c] << ", device " << out[i][c]);
  }
  CHECK(bad == 0);
}

TEST_CASE("stage: ray-box intersection with axis-parallel rays matches closed forms and the reference", "[device][stage][ray]") {
  const glm::vec3 lo(-2.0f, 1.0f, 0.5f), hi(-0.2f, 3.8f, 3.8f);
  struct Ray {
    glm::vec3 o, d, lo, hi;
  };
  std::vector<Ray> rays;
  const glm::vec3 inside(-1.1f, 2.3f, 1.7f);
  for (int a = 0; a < 3; ++a)
    for (float sign : {1.0f, -1.0f}) {
      glm::vec3 d(0.0f);
      d[a] = sign;
      glm::vec3 o = inside;
      o[a] = sign > 0 ? lo[a] - 1.5f : hi[a] + 2.5f;  // outside, looking in along one axis
      rays.push_back({o, d, lo, hi});
      rays.push_back({inside, d, lo, hi});  // from inside
      glm::vec3 beside = o;
      beside[(a + 1) % 3] = hi[(a + 1) % 3] + 0.25f;  // parallel to a slab it lies outside of
      rays.push_back({beside, d, lo, hi});
      glm::vec3 face = o;
      face[(a + 1) % 3] = lo[(a + 1) % 3];  // exactly on a face of that slab: still inside it
      rays.push_back({face, d, lo, hi});
      glm::vec3 behind = o;
      behind[a] = sign > 0 ? hi[a] + 1.0f : lo[a] - 1.0f;  // the box behind the origin
      rays.push_back({behind, d, lo, hi});
      glm::vec3 empty_hi = hi;
      empty_hi[a] = lo[a] - 0.5f;  // an empty (inverted) box: clipped away
      rays.push_back({o, d, lo, empty_hi});
    }
  rays.push_back({glm::vec3(-3.0f, 0.0f, 0.0f), glm::normalize(glm::vec3(1.0f, 1.5f, 1.2f)), lo, hi});
  std::vector<glm::vec4> in;
  for (const Ray& r : rays)
    for (const glm::vec3& x : {r.o, r.d, r.lo, r.hi}) in.emplace_back(x, 0.0f);
  cl::Kernel k(stage_program(), "stage_ray_box");
  const cl::Buffer inputs = upload(in);
  k.set_arg(0, inputs);
  const auto out = run<glm::vec4>(k, rays.size(), 1, 1);
  for (size_t i = 0; i < rays.size(); ++i) {
    const Ray& r = rays[i];
    INFO("ray " << i);
    float tn = 0, tf = 0;
    const bool hit = reference::ray_box_intersect(r.o, r.d, r.lo, r.hi, tn, tf);
    CHECK(hit == (out[i].x == 1.0f));
    // The closed form: along axis a from o, the box is entered at (lo-o)/d and left at (hi-o)/d
    // (swapped going down), where o lies within the other two slabs (faces included).
    int a = -1;
    for (int c = 0; c < 3; ++c)
      if (r.d[c] != 0.0f && r.d[(c + 1) % 3] == 0.0f && r.d[(c + 2) % 3] == 0.0f) a = c;
    if (a >= 0) {
      bool within = r.lo[a] <= r.hi[a];
      for (int c = 0; c < 3; ++c)
        if (c != a) within = within && r.lo[c] <= r.hi[c] && r.o[c] >= r.lo[c] && r.o[c] <= r.hi[c];
      const float t0 = (r.d[a] > 0 ? r.lo[a] - r.o[a] : r.o[a] - r.hi[a]);
      const float t1 = (r.d[a] > 0 ? r.hi[a] - r.o[a] : r.o[a] - r.lo[a]);
      const bool closed_hit = within && t1 >= std::max(t0, 0.0f);
      CHECK(hit == closed_hit);
      if (closed_hit) {
        CHECK(out[i].y == Approx(t0).margin(1e-6));
        CHECK(out[i].z == Approx(t1).margin(1e-6));
      }
    }
    if (hit && out[i].x == 1.0f) {
      CHECK(out[i].y == Approx(tn).margin(1e-6));
      CHECK(out[i].z == Approx(tf).margin(1e-6));
    }
  }
}

namespace {

// The stage program for a scene's modes (render_image's defines, dense buffer storage), so each
// stage runs as compiled for that scene.
cl::Program march_program(const RenderSettings& s, const Camera& cam) {
  std::vector<std::string> files = raymarch_program_files();
  files.push_back("test_entry.cl");
  return cl::Program(test::device_context(), files,
                     mode_defines(s, cam, GradientStorage::stored, DensityFetch::buffer, Storage::dense));
}

// Rays from a sphere around the box towards points in it and up to 20 % beyond it (some miss),
// as (origin, 0), (unit direction, jitter offset) pairs.
std::vector<glm::vec4> stage_rays(const Volume& v, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), in(-0.2f, 1.2f), jitter(0.0f, 1.0f);
  const glm::vec3 centre = 0.5f * (v.box_min() + v.box_max());
  const float radius = glm::length(v.box_size());
  std::vector<glm::vec4> rays;
  for (int i = 0; i < n; ++i) {
    glm::vec3 from(u(rng), u(rng), u(rng));
    from = centre + radius * glm::normalize(from + glm::vec3(1e-3f));
    const glm::vec3 to = v.box_min() + glm::vec3(in(rng), in(rng), in(rng)) * v.box_size();
    rays.emplace_back(from, 0.0f);
    rays.emplace_back(glm::normalize(to - from), i % 3 == 0 ? 0.0f : jitter(rng));
  }
  return rays;
}

enum class Stage { composite, projection, isosurface };

// Runs `stage` on the rays on the device and through the reference's stage of the same name;
// counts the rays whose colour, opacity, depth or sample counts disagree beyond the tolerances.
size_t stage_mismatches(const Fixture& f, const RenderSettings& s, Stage stage, const std::vector<glm::vec4>& rays,
                        size_t* hits) {  // hits: rays the reference gives some opacity
  const Camera cam = make_camera(s.camera, f.volume, 8, 8);
  gpu::RenderParams p = make_render_params(s, cam, f.device.desc());
  const std::vector<glm::vec4> lut = make_device_lut(s);
  if (s.classifier == Classifier::tf) p.tf_zero_below = tf_zero_below(lut);
  const cl::Buffer params = upload(std::vector<gpu::RenderParams>{p}), table = upload(lut), in = upload(rays);
  const cl::Buffer leap_codes = upload(std::vector<cl_uchar>{0}), light = upload(std::vector<float>{1.0f});
  const cl::Program program = march_program(s, cam);
  const char* name = stage == Stage::composite    ? "stage_march_composite"
                     : stage == Stage::projection ? "stage_march_projection"
                                                  : "stage_march_isosurface";
  cl::Kernel k(program, name);
  cl_uint arg = 0;
  k.set_arg(arg++, f.device.density());
  if (stage != Stage::projection) k.set_arg(arg++, f.device.gradient_density());
  k.set_arg(arg++, table);
  if (stage == Stage::composite) k.set_arg(arg++, leap_codes);
  if (stage != Stage::projection) k.set_arg(arg++, light);
  k.set_arg(arg++, params);
  k.set_arg(arg++, in);
  const size_t n = rays.size() / 2;
  const auto out = run<glm::vec4>(k, n, arg, 2);

  const glm::vec3 light_at = reference::light_position(s, cam);
  size_t bad = 0;
  *hits = 0;
  for (size_t i = 0; i < n; ++i) {
    reference::SampleCounts counts;
    reference::SampledVolume v = f.sampled;
    v.counts = &counts;
    reference::RaySamples ray;
    reference::MarchResult want;
    const bool hit = reference::ray_samples(v, s, glm::vec3(rays[2 * i]), glm::vec3(rays[2 * i + 1]), rays[2 * i + 1].w, ray);
    if (hit) {
      want = stage == Stage::composite    ? reference::march_composite(v, s, ray, light_at)
             : stage == Stage::projection ? reference::march_projection(v, s, ray)
                                          : reference::march_isosurface(v, s, ray, light_at);
      *hits += want.rgba.w > 0.0f ? 1 : 0;
    }
    const glm::vec4 c = out[2 * i], extra = out[2 * i + 1];
    std::ostringstream why;
    for (int ch = 0; ch < 4; ++ch)
      if (!test::near(want.rgba[ch], c[ch], 2e-5, 2e-4)) why << " channel " << ch << ": " << want.rgba[ch] << " vs " << c[ch] << ";";
    // The depth: the reference's distance from the origin, the kernel's ray parameter (equal for a
    // unit direction up to rounding); +inf on both sides where nothing is picked.
    if (std::isinf(want.depth) != std::isinf(extra.x) || (!std::isinf(want.depth) && !test::near(want.depth, extra.x, 1e-4, 1e-4)))
      why << " depth " << want.depth << " vs " << extra.x << ";";
    if (hit && int(extra.w) != ray.count) why << " samples on the ray " << ray.count << " vs " << extra.w << ";";
    // One sample of slack: early termination or an isosurface hit exactly at a threshold may fall
    // on the next sample after rounding.
    if (std::fabs(double(counts.primary) - double(extra.y)) > 1.0)
      why << " primary samples " << counts.primary << " vs " << extra.y << ";";
    if (!why.str().empty() && bad++ < 8) UNSCOPED_INFO("ray " << i << ":" << why.str());
  }
  return bad;
}

}  // namespace

TEST_CASE("stage: march_composite matches the reference's on single rays, both orders and both classifiers", "[device][stage][composite]") {
  Fixture f;
  const std::vector<glm::vec4> rays = stage_rays(f.volume, 300, 21);
  for (int variant = 0; variant < 4; ++variant) {
    RenderSettings s;
    s.dt = 0.04f;
    s.depth = true;
    s.light_position = glm::vec3(4.0f, 6.0f, -3.0f);  // not at a camera: the rays start elsewhere
    s.shininess = kShininess;
    s.gain = 4.0f;
    if (variant == 1) s.composite = Composite::backward;
    if (variant >= 2) {
      s.classifier = Classifier::tf;
      s.tf = std::make_shared<TransferFunction>(
          make_preset_transfer_function("viridis", std::string_view("0:0,0.3:0,0.6:0.4,1:0.9")));
      s.gradient_opacity = variant == 3;
      s.composite = variant == 3 ? Composite::backward : Composite::forward;
      s.early_termination = 0.9f;
    }
    INFO("variant " << variant);
    size_t hits = 0;
    CHECK(stage_mismatches(f, s, Stage::composite, rays, &hits) == 0);
    CHECK(hits > rays.size() / 4);
  }
}

TEST_CASE("stage: march_projection matches the reference's for MIP, MinIP and average, depth included", "[device][stage][mip]") {
  Fixture f;
  const std::vector<glm::vec4> rays = stage_rays(f.volume, 300, 22);
  for (Blend blend : {Blend::mip, Blend::minip, Blend::average}) {
    RenderSettings s;
    s.dt = 0.03f;
    s.depth = true;
    s.blend = blend;
    s.classifier = Classifier::tf;
    s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("magma", std::string_view("0:0.1,1:1")));
    INFO(mode_name(blend));
    size_t hits = 0;
    CHECK(stage_mismatches(f, s, Stage::projection, rays, &hits) == 0);
    CHECK(hits > rays.size() / 4);
  }
}

TEST_CASE("stage: march_isosurface matches the reference's hit, depth and shading", "[device][stage][iso]") {
  Fixture f;
  const std::vector<glm::vec4> rays = stage_rays(f.volume, 300, 23);
  RenderSettings s;
  s.dt = 0.05f;
  s.blend = Blend::isosurface;
  s.iso_value = 0.6f;
  s.light_position = glm::vec3(-3.0f, 5.0f, 2.0f);
  s.classifier = Classifier::tf;
  s.tf = std::make_shared<TransferFunction>(make_preset_transfer_function("viridis", std::string_view("0:1,1:1")));
  size_t hits = 0;
  CHECK(stage_mismatches(f, s, Stage::isosurface, rays, &hits) == 0);
  CHECK(hits > rays.size() / 4);
}
