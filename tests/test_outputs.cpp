// Outputs for pipelines: the 16-bit PNG through libpng, the EXR through OpenEXR's API (colour,
// alpha, Z), and the depth both backends compute (device against reference, closed forms).
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <png.h>
#include <unistd.h>

#include "device_fixture.h"
#include "png_read.h"
#include "image/image.h"
#include "volume/procedural.h"

using namespace vr;
using vr::test::Png;
using vr::test::read_png;

namespace {

std::string tmp(const std::string& name) { return "/tmp/vr_outputs_" + std::to_string(::getpid()) + "_" + name; }

// A 7x5 image with values across [0, 1] and beyond, alpha from 0 to 1, premultiplied.
Image test_image() {
  Image img(7, 5);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) {
      const float a = float(x) / 6.0f;
      const glm::vec3 c(float(y) / 4.0f, 0.37f + 0.01f * float(x), 1e-5f * float(x + 7 * y));
      img.at(x, y) = glm::vec4(c * a, a);
    }
  img.at(3, 2) = glm::vec4(1.5f, -0.25f, 3.0f, 1.0f);  // out of range: clamped in PNG, kept in EXR
  return img;
}

struct Exr {
  int width = 0, height = 0;
  std::vector<float> r, g, b, a, z;
  Imf::ChannelList channels;
};

Exr read_exr(const std::string& path) {
  Imf::InputFile file(path.c_str());
  const Imath::Box2i dw = file.header().dataWindow();
  Exr e;
  e.width = dw.max.x - dw.min.x + 1;
  e.height = dw.max.y - dw.min.y + 1;
  e.channels = file.header().channels();
  const size_t n = size_t(e.width) * size_t(e.height);
  Imf::FrameBuffer fb;
  for (auto [name, v] : {std::pair{"R", &e.r}, {"G", &e.g}, {"B", &e.b}, {"A", &e.a}, {"Z", &e.z}}) {
    if (!e.channels.findChannel(name)) continue;
    v->assign(n, -1.0f);
    fb.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(v->data()), sizeof(float),
                               sizeof(float) * size_t(e.width)));
  }
  file.setFrameBuffer(fb);
  file.readPixels(dw.min.y, dw.max.y);
  return e;
}

}  // namespace

TEST_CASE("16-bit PNG round trip through libpng: gamma-encoded, RGB over the background or RGBA", "[image][png]") {
  const Image img = test_image();
  const std::string path = tmp("16.png");
  for (const bool alpha : {false, true}) {
    INFO("alpha " << alpha);
    EncodeOptions enc;
    enc.bit_depth = 16;
    enc.alpha = alpha;
    enc.background = glm::vec3(0.25f, 0.5f, 0.0f);
    write_image(path, img, enc);
    const Png png = read_png(path);
    REQUIRE(png.width == 7);
    REQUIRE(png.height == 5);
    CHECK(png.bit_depth == 16);
    REQUIRE(png.channels == (alpha ? 4 : 3));
    // The definition: v = clamp(c)^(1/2.2) * 65535, rounded; alpha linear; colour over the
    // background, or un-premultiplied with alpha.
    auto expect = [](float v, float inv_gamma) {
      return uint16_t(std::lround(std::pow(std::min(std::max(v, 0.0f), 1.0f), inv_gamma) * 65535.0f));
    };
    int distinct_from_8bit = 0;
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      const glm::vec4 p = img.pixels[i];
      const glm::vec3 c = alpha ? (p.w > 0 ? glm::vec3(p) / p.w : glm::vec3(0.0f)) : glm::vec3(p) + (1 - p.w) * enc.background;
      for (int ch = 0; ch < 3; ++ch) {
        const uint16_t s = png.samples[i * size_t(png.channels) + size_t(ch)];
        CHECK(s == expect(c[ch], 1.0f / 2.2f));
        distinct_from_8bit += s % 257 != 0;  // not a widened 8-bit value
      }
      if (alpha) CHECK(png.samples[i * 4 + 3] == expect(p.w, 1.0f));
    }
    CHECK(distinct_from_8bit > 50);
  }
  // 8 bits through the same writer.
  write_image(path, img, EncodeOptions{});
  const Png png8 = read_png(path);
  CHECK(png8.bit_depth == 8);
  CHECK(png8.samples[6 * 3 + 1] == uint16_t(std::lround(std::pow(0.43f, 1.0f / 2.2f) * 255.0f)));  // pixel (6,0): a = 1
  std::remove(path.c_str());
}

TEST_CASE("EXR round trip through OpenEXR: float exact, half within 2^-11, Z exact", "[image][exr]") {
  Image img = test_image();
  img.depth.resize(img.pixels.size());
  for (size_t i = 0; i < img.depth.size(); ++i)
    img.depth[i] = i % 5 == 0 ? std::numeric_limits<float>::infinity() : 0.1f + 0.0123f * float(i);
  const std::string path = tmp("rt.exr");
  for (const ExrType type : {ExrType::float32, ExrType::half}) {
    EncodeOptions enc;
    enc.exr_type = type;
    enc.background = glm::vec3(1.0f);  // EXR keeps premultiplied colour and alpha: no background
    write_image(path, img, enc);
    const Exr e = read_exr(path);
    REQUIRE(e.width == 7);
    REQUIRE(e.height == 5);
    const Imf::PixelType colour = type == ExrType::half ? Imf::HALF : Imf::FLOAT;
    for (const char* c : {"R", "G", "B", "A"}) {
      REQUIRE(e.channels.findChannel(c));
      CHECK(e.channels.findChannel(c)->type == colour);
    }
    REQUIRE(e.channels.findChannel("Z"));
    CHECK(e.channels.findChannel("Z")->type == Imf::FLOAT);
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      const float got[4] = {e.r[i], e.g[i], e.b[i], e.a[i]};
      for (int c = 0; c < 4; ++c) {
        const float want = img.pixels[i][c];
        INFO("pixel " << i << " channel " << c << " want " << want << " got " << got[c]);
        if (type == ExrType::float32) {
          CHECK(got[c] == want);
        } else {
          // Half has 11 significant bits: rounding is within 2^-11 of the value, or half its
          // subnormal step (2^-25) below 2^-14.
          CHECK(std::abs(got[c] - want) <= std::max(std::ldexp(std::abs(want), -11), std::ldexp(1.0f, -25)));
        }
      }
      CHECK(e.z[i] == img.depth[i]);  // +inf stays +inf
    }
  }
  // Without depth there is no Z channel.
  img.depth.clear();
  write_image(path, img, EncodeOptions{});
  CHECK_FALSE(read_exr(path).channels.findChannel("Z"));
  std::remove(path.c_str());
}

TEST_CASE("one-channel depth PFM round trip", "[image]") {
  Image img(3, 2);
  img.depth = {1.0f, 2.0f, 3.0f, std::numeric_limits<float>::infinity(), 5.0f, 6.0f};
  const std::string path = tmp("d.pfm");
  write_depth_pfm(path, img);
  int w = 0, h = 0;
  CHECK(read_pfm_gray(path, w, h) == img.depth);
  CHECK(w == 3);
  CHECK(h == 2);
  std::remove(path.c_str());
}

namespace {

RenderSettings depth_settings(int w, int h) {
  RenderSettings s = test::buffer_fetch_settings();
  s.width = w;
  s.height = h;
  s.depth = true;
  s.light_offset = {2.0f, 2.0f, 0.0f};
  return s;
}

std::shared_ptr<TransferFunction> ramp_tf() {
  return std::make_shared<TransferFunction>(make_preset_transfer_function("viridis", std::string_view("0:0,0.3:0.05,1:0.6")));
}

}  // namespace

TEST_CASE("depth: device and reference agree within dt in every blend mode", "[device][render][depth]") {
  const Volume volumes[] = {make_procedural("sphere:32", 1), make_procedural("marschner-lobb:32", 1)};
  struct Case {
    const char* name;
    void (*apply)(RenderSettings&);
    int min_finite = 100;  // pixels with a depth, so the test sees real depths
  };
  const Case cases[] = {
      // The report's classifier is faint on these volumes (A stays below 0.1 on most rays).
      {"composite report threshold 0.02", [](RenderSettings& s) { s.depth_threshold = 0.02f; }, 20},
      {"composite tf", [](RenderSettings& s) { s.classifier = Classifier::tf; s.tf = ramp_tf(); }},
      {"composite tf orthographic orbit jitter clipped",
       [](RenderSettings& s) {
         s.classifier = Classifier::tf;
         s.tf = ramp_tf();
         s.depth_threshold = 0.3f;
         s.camera.projection = Projection::orthographic;
         s.camera.azimuth = 35.0f;
         s.camera.elevation = 20.0f;
         s.jitter = true;
         s.clips = {{0, 0.1f, 0.7f}};
       }},
      {"isosurface", [](RenderSettings& s) { s.blend = Blend::isosurface; s.iso_value = 0.45f; }},
      {"isosurface orthographic", [](RenderSettings& s) { s.blend = Blend::isosurface; s.camera.projection = Projection::orthographic; }},
      {"mip", [](RenderSettings& s) { s.blend = Blend::mip; }},
      {"minip", [](RenderSettings& s) { s.blend = Blend::minip; }},
      {"average", [](RenderSettings& s) { s.blend = Blend::average; s.camera.azimuth = 20.0f; }},
  };
  for (const Volume& v : volumes)
    for (const Case& c : cases) {
      RenderSettings s = depth_settings(40, 32);
      c.apply(s);
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      const Image ref = test::render_reference(v, s, cam);
      const Image dev = test::render_device(test::device_context(), v, s, cam);
      REQUIRE(ref.depth.size() == ref.pixels.size());
      REQUIRE(dev.depth.size() == dev.pixels.size());
      int finite_mismatch = 0, finite = 0;
      double max_diff = 0;
      for (size_t i = 0; i < ref.depth.size(); ++i) {
        if (std::isfinite(ref.depth[i]) != std::isfinite(dev.depth[i])) {
          ++finite_mismatch;
        } else if (std::isfinite(ref.depth[i])) {
          ++finite;
          max_diff = std::max(max_diff, double(std::abs(ref.depth[i] - dev.depth[i])));
        }
      }
      INFO(v.source.name << ": " << c.name << ": finite " << finite << " mismatched " << finite_mismatch << " max diff "
                         << max_diff);
      CHECK(finite >= c.min_finite);
      CHECK(finite_mismatch == 0);
      CHECK(max_diff <= double(s.dt) * 1.001);
      // Depth output leaves the image as it is (same bytes without it).
      RenderSettings plain = s;
      plain.depth = false;
      const Image dev_plain = test::render_device(test::device_context(), v, plain, cam);
      CHECK(dev_plain.pixels == dev.pixels);
      CHECK(dev_plain.depth.empty());
    }
}

TEST_CASE("depth: closed forms on the sphere, monotone in the threshold", "[render][depth]") {
  // sphere: 0.5 (1 - tanh((r - 0.35) / 0.08)), 0.5 at r = 0.35 around the box centre (0.5)^3.
  const Volume v = make_procedural("sphere:33", 1);
  for (const Projection projection : {Projection::perspective, Projection::orthographic}) {
    RenderSettings s = depth_settings(33, 33);
    s.blend = Blend::isosurface;
    s.iso_value = 0.5f;
    s.camera.projection = projection;
    const Camera cam = make_camera(s.camera, v, s.width, s.height);
    const Image img = test::render_reference(v, s, cam);
    // The centre pixel's ray runs through the sphere's centre: distance from the camera (or its
    // image plane, the same on the axis) to the centre, less the radius; a corner's ray misses.
    const float expect = glm::distance(cam.position, glm::vec3(0.5f)) - 0.35f;
    INFO("projection " << int(projection) << " centre depth " << img.depth[16 * 33 + 16] << " expected " << expect);
    CHECK(std::abs(img.depth[16 * 33 + 16] - expect) <= 0.01f);  // the 32-cell grid's interpolation error
    CHECK(std::isinf(img.depth[0]));
  }
  // Compositing: a higher threshold is reached no nearer; a ray that reaches none is +inf.
  RenderSettings lo = depth_settings(24, 24);
  lo.classifier = Classifier::tf;
  lo.tf = ramp_tf();
  RenderSettings hi = lo;
  lo.depth_threshold = 0.2f;
  hi.depth_threshold = 0.9f;
  const Camera cam = make_camera(lo.camera, v, lo.width, lo.height);
  const Image a = test::render_reference(v, lo, cam), b = test::render_reference(v, hi, cam);
  int nearer = 0, reached = 0;
  for (size_t i = 0; i < a.depth.size(); ++i) {
    nearer += a.depth[i] < b.depth[i];
    reached += std::isfinite(a.depth[i]);
    CHECK(a.depth[i] <= b.depth[i]);
    CHECK(std::isfinite(a.depth[i]) == (a.pixels[i].w >= 0.2f));
  }
  CHECK(nearer > 10);
  CHECK(reached > 10);
}

TEST_CASE("an EXR of a render carries the backend's depth as Z and its premultiplied pixels", "[device][render][depth][exr]") {
  const Volume v = make_procedural("sphere:24", 1);
  RenderSettings s = depth_settings(32, 24);
  s.classifier = Classifier::tf;
  s.tf = ramp_tf();
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  const std::string path = tmp("render.exr");
  for (const bool device : {false, true}) {
    INFO(std::string(device ? "device" : "reference"));
    const Image img = device ? test::render_device(test::device_context(), v, s, cam) : test::render_reference(v, s, cam);
    EncodeOptions enc;
    enc.exr_type = ExrType::float32;
    write_image(path, img, enc);
    const Exr e = read_exr(path);
    REQUIRE(e.z.size() == img.depth.size());
    CHECK(e.z == img.depth);
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      CHECK(e.r[i] == img.pixels[i].x);
      CHECK(e.a[i] == img.pixels[i].w);
    }
  }
  std::remove(path.c_str());
}
