// Bugs and bad inputs found in review (issue 12, part 7): empty or out-of-box clip intervals give
// exactly the background on both backends; every floating-point value is finite or exit 2, on the
// command line and in scene files; --early-termination in (0, 1]; exit 1 means "out of tolerance"
// only and internal errors exit 70.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include <catch2/catch.hpp>

#include "device_fixture.h"
#include "run_cli.h"
#include "util/error.h"
#include "volume/procedural.h"

using namespace vr;
using vr::test::line_count;
using vr::test::run_volrender;

namespace {

std::string tmp(const std::string& name) { return "/tmp/vr_bad_input_" + std::to_string(::getpid()) + "_" + name; }

bool exists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f) std::fclose(f);
  return f != nullptr;
}

}  // namespace

TEST_CASE("clip intervals that do not meet, or lie outside the box, render exactly the background", "[device][render][clip]") {
  // A volume that fills the box, so any sample that survives shows.
  const Volume v = make_procedural("marschner-lobb:16", 1);
  const std::vector<ClipRange> empty_clips[] = {
      {{0, 0.0f, 0.3f}, {0, 0.6f, 1.0f}},  // disjoint: used to render the slab [0.3, 0.6] between them
      {{0, 1.5f, 2.0f}},                   // beyond the x = 1 face: used to smear that face
      {{1, -2.0f, -1.0f}},                 // below the y = 0 face
      {{2, 0.7f, 0.9f}, {2, 0.1f, 0.2f}}};
  for (Blend blend : {Blend::composite, Blend::mip, Blend::isosurface})
    for (Shadows sh : {Shadows::none, Shadows::rays, Shadows::volume}) {
      RenderSettings s = test::buffer_fetch_settings();
      s.width = 20;
      s.height = 16;
      s.blend = blend;
      s.iso_value = 0.3f;
      s.shadows = sh;
      s.light_offset = {5.0f, 0.0f, 0.0f};
      const Camera cam = make_camera(s.camera, v, s.width, s.height);
      // The scene is not empty without the clips (the check below could not fail otherwise).
      REQUIRE(test::channel_sum(test::render_reference(v, s, cam)) > 1.0);
      REQUIRE(test::channel_sum(test::render_device(test::device_context(), v, s, cam)) > 1.0);
      for (const auto& clips : empty_clips) {
        s.clips = clips;
        INFO("blend " << int(blend) << " shadows " << int(sh) << " clip axis " << clips[0].axis << " ["
                      << clips[0].min << ", " << clips[0].max << "]");
        for (const Image& img :
             {test::render_reference(v, s, cam), test::render_device(test::device_context(), v, s, cam)})
          for (const auto& p : img.pixels) REQUIRE(p == glm::vec4(0.0f));
      }
    }
  // A valid interval beside them still renders (the fix refuses only empty boxes).
  RenderSettings s = test::buffer_fetch_settings();
  s.width = s.height = 16;
  s.clips = {{0, 0.3f, 0.6f}};
  const Camera cam = make_camera(s.camera, v, s.width, s.height);
  CHECK(test::channel_sum(test::render_device(test::device_context(), v, s, cam)) > 1.0);
}

TEST_CASE("every float field of the settings must be finite", "[render][validate]") {
  const Volume v = make_procedural("sphere:8", 1);
  const float bad[] = {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                       std::numeric_limits<float>::quiet_NaN()};
  using Mutate = void (*)(RenderSettings&, float);
  const std::pair<const char*, Mutate> fields[] = {
      {"kappa", [](RenderSettings& s, float x) { s.kappa = x; }},
      {"gain", [](RenderSettings& s, float x) { s.gain = x; }},
      {"ambient", [](RenderSettings& s, float x) { s.ambient = x; }},
      {"early_termination", [](RenderSettings& s, float x) { s.early_termination = x; }},
      {"light_position", [](RenderSettings& s, float x) { s.light_position = glm::vec3(0.0f, x, 0.0f); }},
      {"light_offset", [](RenderSettings& s, float x) { s.light_offset.z = x; }},
      {"light_color", [](RenderSettings& s, float x) { s.light_color.y = x; }},
      {"camera position", [](RenderSettings& s, float x) { s.camera.position = glm::vec3(0.0f, 0.0f, x); }},
      {"look_at", [](RenderSettings& s, float x) { s.camera.look_at = glm::vec3(x, 0.0f, 0.0f); }},
      {"up", [](RenderSettings& s, float x) { s.camera.up = glm::vec3(0.0f, x, 0.0f); }},
      {"fov", [](RenderSettings& s, float x) { s.camera.fov_degrees = x; }},
      {"ortho_height", [](RenderSettings& s, float x) { s.camera.ortho_height = x; }},
      {"azimuth", [](RenderSettings& s, float x) { s.camera.azimuth = x; }},
      {"distance", [](RenderSettings& s, float x) { s.camera.distance = x; }},
      {"clip", [](RenderSettings& s, float x) { s.clips = {{0, -1.0f, x}}; }},
      {"iso", [](RenderSettings& s, float x) { s.iso_value = x; }},
      {"specular", [](RenderSettings& s, float x) { s.specular = x; }}};
  for (const auto& [name, mutate] : fields)
    for (float x : bad) {
      INFO(name << " = " << x);
      RenderSettings s;
      mutate(s, x);
      CHECK_THROWS_AS(validate(s, v), InputError);
    }
  RenderSettings s;
  CHECK_NOTHROW(validate(s, v));
  for (float e : {0.0f, -0.5f, 1.0001f, 3.0f}) {
    s.early_termination = e;
    CHECK_THROWS_AS(validate(s, v), InputError);
  }
  s.early_termination = 1.0f;
  CHECK_NOTHROW(validate(s, v));
}

TEST_CASE("non-finite numbers are refused with exit 2 on the command line and in scene files", "[cli][validate]") {
  const std::string out = tmp("x.png");
  const std::string base = "render --procedural sphere:8 --width 8 --height 8 --backend reference ";
  const char* bad[] = {"--kappa inf",         "--kappa nan",           "--light nan,0,0",       "--light-offset 0,inf,0",
                       "--light-color 1,nan,1", "--background 0,inf,0", "--camera-pos 0,0,inf", "--look-at -inf,0,0",
                       "--up 0,nan,0",        "--fov nan",             "--dt inf",              "--gain 1e39",
                       "--ambient -inf",      "--azimuth nan",         "--elevation inf",       "--distance inf",
                       "--projection orthographic --ortho-height inf", "--clip x:0:inf",      "--clip y:nan:1",
                       "--iso nan",           "--gradient-boost inf",  "--gamma inf",           "--shadow-dt nan",
                       "--opacity-unit-distance inf --colormap gray",  "--early-termination 3",
                       "--early-termination 0", "--early-termination 1.01", "--early-termination nan"};
  for (const char* flags : bad) {
    INFO(flags);
    const auto r = run_volrender(base + flags + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.rfind("volrender: ", 0) == 0);
    CHECK_FALSE(exists(out));
  }
  // The volume options and the other subcommands' numbers go through the same rule.
  for (const char* cmd : {"info --procedural sphere:8 --backend reference --nan-as inf",
                          "render --volume x.vtk --range 0,inf --backend reference --out x.png",
                          "compare --procedural sphere:8 --width 8 --height 8 --tolerance nan,0"}) {
    INFO(cmd);
    const auto r = run_volrender(cmd);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find("finite") != std::string::npos);
  }
  // Scene files feed the same options: a string "inf" is refused there too.
  const std::string scene = tmp("scene.json");
  for (const char* json : {R"({"kappa": "inf"})", R"({"light": ["nan", 0, 0]})", R"({"background": [0, "inf", 0]})",
                           R"({"camera-pos": [0, 0, "-inf"]})", R"({"early-termination": 3})"}) {
    INFO(json);
    std::ofstream(scene) << json;
    const auto r = run_volrender(base + "--scene " + scene + " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK_FALSE(exists(out));
  }
  std::remove(scene.c_str());
  // Finite values at the edges are accepted.
  const auto r = run_volrender(base + "--early-termination 1 --kappa 0 --light -1e3,0,1e3 --out " + out);
  CHECK(r.exit_code == 0);
  std::remove(out.c_str());
}

TEST_CASE("an internal error exits 70, never 1 (which means out of tolerance)", "[device][cli][failure]") {
  // A kernel directory whose ray-march program lacks the kernel the host asks for: the OpenCL
  // call fails with CL_INVALID_KERNEL_NAME, a bug of the program, not of the user's input.
  const std::string dir = tmp("kernels");
  REQUIRE(std::system(("mkdir -p " + dir + " && cp " VOLRENDER_SOURCE_DIR "/kernels/* " + dir +
                       " && sed -i 's/__kernel void render_image(/__kernel void render_image_renamed(/' " + dir +
                       "/raymarch.cl")
                          .c_str()) == 0);
  const std::string out = tmp("internal.png");
  const auto r = run_volrender("render --procedural sphere:8 --width 8 --height 8 --out " + out,
                               "VOLRENDER_KERNEL_DIR=" + dir + " VOLRENDER_CACHE_DIR=off");
  INFO(r.err);
  CHECK(r.exit_code == kExitInternal);
  CHECK(r.exit_code == 70);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.rfind("volrender: ", 0) == 0);
  CHECK_FALSE(exists(out));
  // An unreadable kernel directory is the user's environment: exit 2.
  const auto missing = run_volrender("render --procedural sphere:8 --width 8 --height 8 --out " + out,
                                     "VOLRENDER_KERNEL_DIR=" + dir + "/missing VOLRENDER_CACHE_DIR=off");
  CHECK(missing.exit_code == 2);
  CHECK(line_count(missing.err) == 1);
  std::system(("rm -rf " + dir).c_str());
}
