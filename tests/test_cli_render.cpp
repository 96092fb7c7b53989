// Command-line behaviour of render, compare, diff, montage and bench's JSON: outputs, key lines, and every
// usage/input error exits 2 with one line and leaves no output file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "image/image.h"
#include "run_cli.h"

using vr::test::line_count;
using vr::test::run_volrender;

namespace {
std::string tmp(const std::string& name) { return "/tmp/vr_cli_render_" + std::to_string(::getpid()) + "_" + name; }
bool exists(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f) std::fclose(f);
  return f != nullptr;
}
// A PNG's width from its IHDR chunk (big-endian at byte 16); 0 when unreadable.
long png_width(const std::string& path) {
  const std::string bytes = vr::test::read_text(path);
  if (bytes.size() < 24) return 0;
  long w = 0;
  for (int i = 16; i < 20; ++i) w = w * 256 + static_cast<unsigned char>(bytes[size_t(i)]);
  return w;
}
}  // namespace

TEST_CASE("render writes PNG and PFM on the reference backend", "[cli]") {
  const std::string png = tmp("a.png"), pfm = tmp("a.pfm"), rgba = tmp("rgba.png");
  auto r = run_volrender("render --procedural sphere:16 --width 24 --height 16 --backend reference --out " + png);
  CHECK(r.exit_code == 0);
  CHECK(r.err.empty());
  const std::string bytes = vr::test::read_text(png);
  REQUIRE(bytes.size() > 8);
  CHECK(bytes.substr(1, 3) == "PNG");
  r = run_volrender("render --procedural sphere:16 --width 24 --height 16 --backend reference --background 0.5,0.5,0.5 --out " + pfm);
  REQUIRE(r.exit_code == 0);
  int w = 0, h = 0;
  const auto rgb = vr::read_pfm(pfm, w, h);
  CHECK(w == 24);
  CHECK(h == 16);
  CHECK(rgb[0] == glm::vec3(0.5f));  // a corner pixel misses the volume: background only
  r = run_volrender("render --procedural sphere:16 --width 24 --height 16 --backend reference --alpha --out " + rgba);
  CHECK(r.exit_code == 0);
  for (const auto& f : {png, pfm, rgba}) std::remove(f.c_str());
}

TEST_CASE("render rejects bad values with one line and exit 2, writing nothing", "[cli]") {
  const std::string out = tmp("bad.png");
  const char* bad[] = {"--dt 0",           "--dt -1",           "--dt 1e-9",          "--width 0",
                       "--height 99999",   "--interp cubic",    "--composite sideways", "--shadows soft",
                       "--fov 180",        "--up 0,0,1",        "--camera-pos 0.5,0.5,0.5 --look-at 0.5,0.5,0.5",
                       "--gamma 0",        "--shininess -1",    "--light 1,2",        "--light 0,0,0 --light-offset 1,1,1",
                       "--report-camera --camera-pos 0,0,-2", "--gradients compressed", "--density-fetch texture"};
  for (const char* flags : bad) {
    INFO(flags);
    const auto r = run_volrender(std::string("render --procedural sphere:8 --width 8 --height 8 --backend reference ") + flags +
                                 " --out " + out);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK_FALSE(exists(out));
  }
  auto r = run_volrender("render --procedural sphere:8 --backend reference --out " + tmp("x.jpg"));
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("unknown output format") != std::string::npos);
  r = run_volrender("render --procedural sphere:8 --width 8 --height 8 --backend reference --out /nonexistent-dir/x.png");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("/nonexistent-dir/x.png") != std::string::npos);
}

TEST_CASE("compare prints the documented keys and passes on the default scene settings", "[device][cli]") {
  const std::string diff = tmp("diff.png");
  for (const char* mode : {"--interp trilinear", "--interp nearest --shadows rays --composite backward"}) {
    INFO(mode);
    const auto r = run_volrender(std::string("compare --procedural plume:32 --width 64 --height 48 ") + mode + " --diff " + diff);
    INFO("stderr: " << r.err);  // a sanitizer report at exit shows up here
    CHECK(r.exit_code == 0);
    for (const char* key : {"density_fetch: ", "gradients: ", "max_abs_error: ", "mean_abs_error: ", "frac_over_1_255: ",
                            "within_tolerance: yes"})
      CHECK(r.out.find(key) != std::string::npos);
    CHECK(exists(diff));
  }
  // An impossible tolerance fails with exit 1 and says so.
  auto r = run_volrender("compare --procedural plume:32 --width 32 --height 32 --interp nearest --tolerance 0,-1");
  CHECK(r.exit_code == 1);
  CHECK(r.out.find("within_tolerance: no") != std::string::npos);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("3-D image") == std::string::npos);
  // With densities from an image, the failure names the sampler and the way to take it out.
  if (run_volrender("devices").out.find("image3d_max: none") == std::string::npos) {
    r = run_volrender("compare --procedural plume:32 --width 32 --height 32 --density-fetch image --tolerance 0,-1");
    CHECK(r.exit_code == 1);
    CHECK(r.out.find("density_fetch: image") != std::string::npos);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find("--density-fetch buffer") != std::string::npos);
  }
  std::remove(diff.c_str());
}

TEST_CASE("diff and montage", "[cli]") {
  const std::string a = tmp("a.pfm"), b = tmp("b.pfm"), pa = tmp("a.png"), sheet = tmp("sheet.png"), heat = tmp("heat.png");
  const std::string base = "render --procedural sphere:12 --width 16 --height 16 --backend reference ";
  REQUIRE(run_volrender(base + "--out " + a).exit_code == 0);
  REQUIRE(run_volrender(base + "--gain 10 --out " + b).exit_code == 0);
  REQUIRE(run_volrender(base + "--out " + pa).exit_code == 0);
  auto r = run_volrender("diff " + a + " " + a);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("max_abs_error: 0\n") != std::string::npos);
  r = run_volrender("diff " + a + " " + b + " --out " + heat);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("max_abs_error: 0\n") == std::string::npos);
  CHECK(exists(heat));
  r = run_volrender("montage --out " + sheet + " " + pa + "=one " + pa + "=two");
  CHECK(r.exit_code == 0);
  CHECK(exists(sheet));
  // Two tiles make two columns, whatever --columns allows (default 4): the sheet is as wide as
  // one asked for with --columns 2, and narrower than a full row of four.
  const std::string three = tmp("sheet3.png"), four = tmp("sheet4.png");
  REQUIRE(run_volrender("montage --columns 2 --out " + three + " " + pa + "=a " + pa + "=b " + pa + "=c").exit_code == 0);
  REQUIRE(run_volrender("montage --out " + four + " " + pa + "=a " + pa + "=b " + pa + "=c " + pa + "=d").exit_code == 0);
  CHECK(png_width(sheet) == png_width(three));
  CHECK(png_width(sheet) < png_width(four));
  std::remove(three.c_str());
  std::remove(four.c_str());
  r = run_volrender("montage --out " + sheet + " /nonexistent.png=x");
  CHECK(r.exit_code == 2);
  r = run_volrender("diff " + a + " /nonexistent.pfm");
  CHECK(r.exit_code == 2);
  for (const auto& f : {a, b, pa, sheet, heat}) std::remove(f.c_str());
}

TEST_CASE("a dumped scene replays to identical bytes, and flags override it", "[device][cli]") {
  const std::string scene = tmp("scene.json"), a = tmp("scene_a.png"), b = tmp("scene_b.png"), c = tmp("scene_c.png");
  auto r = run_volrender("render --procedural marschner-lobb:24 --width 40 --height 30 --colormap magma --opacity-points "
                         "0:0,0.5:0.1,1:0.7 --headlight --azimuth 30 --elevation 20 --jitter --frame 2 --clip x:0.1:0.9 "
                         "--clip y:0:0.8 --opacity-unit-distance 0.01 --out " + a + " --dump-scene " + scene);
  REQUIRE(r.exit_code == 0);
  const std::string json = vr::test::read_text(scene);
  CHECK(json.find("\"colormap\": \"magma\"") != std::string::npos);
  CHECK(json.find("\"headlight\": true") != std::string::npos);
  CHECK(json.find("\"x:0.1:0.9\"") != std::string::npos);
  r = run_volrender("render --scene " + scene + " --out " + b);
  REQUIRE(r.exit_code == 0);
  CHECK(vr::test::read_text(a) == vr::test::read_text(b));
  r = run_volrender("render --scene " + scene + " --width 20 --out " + c);
  REQUIRE(r.exit_code == 0);
  CHECK(vr::test::read_text(a) != vr::test::read_text(c));
  for (const auto& f : {scene, a, b, c}) std::remove(f.c_str());
}

TEST_CASE("bad scene files exit 2 with one line", "[cli]") {
  const std::string scene = tmp("bad_scene.json");
  for (const char* text : {"{\"widht\": 3}", "{\"width\": -3}", "{\"width\": ", "[1, 2]", "{\"interp\": \"cubic\"}",
                           "{\"light-offset\": [1, 2]}", "{\"width\": {\"a\": 1}}"}) {
    INFO(text);
    std::FILE* f = std::fopen(scene.c_str(), "wb");
    std::fputs(text, f);
    std::fclose(f);
    const auto r = run_volrender("render --backend reference --procedural sphere:8 --scene " + scene + " --out " + tmp("never.png"));
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK_FALSE(exists(tmp("never.png")));
  }
  const auto r = run_volrender("render --backend reference --scene /nonexistent.json --out " + tmp("never.png"));
  CHECK(r.exit_code == 2);
  std::remove(scene.c_str());
}

TEST_CASE("file-only options beside --procedural are refused, also from a scene; the command line's volume wins", "[cli]") {
  for (const char* flags : {"--range 0,2", "--dims 8,8,8", "--dtype uint8", "--endian big", "--spacing 1,1,1",
                            "--header-bytes 4", "--nan-as 0"}) {
    INFO(flags);
    const auto r = run_volrender(std::string("info --backend reference --procedural sphere:8 ") + flags);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(std::string(flags).substr(0, std::string(flags).find(' '))) != std::string::npos);
  }
  CHECK(run_volrender("info --backend reference --procedural sphere:8 --max-voxels 1000").exit_code == 0);
  const std::string scene = tmp("exclusive_scene.json"), out = tmp("exclusive.png");
  auto write = [&](const char* text) {
    std::FILE* f = std::fopen(scene.c_str(), "wb");
    std::fputs(text, f);
    std::fclose(f);
  };
  const std::string render = "render --backend reference --width 8 --height 8 --scene " + scene + " --out " + out;
  // Both in the scene: refused, naming the keys.
  write("{\"procedural\": \"sphere:8\", \"range\": [0, 2]}");
  auto r = run_volrender(render);
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("'range' and 'procedural' exclude each other") != std::string::npos);
  CHECK_FALSE(exists(out));
  // --procedural on the command line replaces the scene's file and its --range (the file does not exist).
  write("{\"volume\": \"/nonexistent/volume.nrrd\", \"range\": [0, 2]}");
  r = run_volrender(render + " --procedural sphere:8");
  CHECK(r.exit_code == 0);
  CHECK(exists(out));
  // Without the override the scene's file is read (and does not exist).
  r = run_volrender(render);
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("/nonexistent/volume.nrrd") != std::string::npos);
  // A command-line --volume drops the scene's file options too: the same bytes as without the scene.
  const std::string bucky = VOLRENDER_SOURCE_DIR "/data/derived/bucky_32x32x32.a5.bin", plain = tmp("exclusive_plain.png");
  write("{\"volume\": \"/nonexistent/volume.raw\", \"range\": [0, 0.25], \"dims\": [4, 4, 4], \"dtype\": \"uint8\"}");
  REQUIRE(run_volrender(render + " --volume " + bucky).exit_code == 0);
  REQUIRE(run_volrender("render --backend reference --width 8 --height 8 --volume " + bucky + " --out " + plain).exit_code == 0);
  CHECK(vr::test::read_text(out) == vr::test::read_text(plain));
  std::remove(plain.c_str());
  // A file option on the command line does not replace the scene's volume: it conflicts with it.
  std::remove(out.c_str());
  write("{\"procedural\": \"sphere:8\"}");
  r = run_volrender(render + " --range 0,1");
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("'procedural' excludes --range given on the command line") != std::string::npos);
  CHECK_FALSE(exists(out));
  // A dumped procedural scene carries no file-only defaults (--endian), so it replays.
  r = run_volrender("render --backend reference --procedural sphere:8 --width 8 --height 8 --out " + out +
                    " --dump-scene " + scene);
  REQUIRE(r.exit_code == 0);
  CHECK(vr::test::read_text(scene).find("endian") == std::string::npos);
  CHECK(run_volrender(render).exit_code == 0);
  for (const auto& f : {scene, out}) std::remove(f.c_str());
}

namespace {
// An 8^3 float32 raw file: a radial bump, 1 at the centre voxel (4,4,4) and 0 at and beyond
// radius 4, times `scale`.
void write_bump(const std::string& path, float scale) {
  std::vector<float> v;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) {
        const float r = std::sqrt(float((i - 4) * (i - 4) + (j - 4) * (j - 4) + (k - 4) * (k - 4)));
        v.push_back(scale * std::max(0.0f, 1.0f - r / 4.0f));
      }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  std::fwrite(v.data(), sizeof(float), v.size(), f);
  std::fclose(f);
}

// --sequence A B renders frame i exactly as --volume file_i with the one window over all files.
void check_sequence_matches_single_files(const std::string& backend) {
  const std::string a = tmp("seq_a.raw"), b = tmp("seq_b.raw"), out = tmp("seq.pfm");
  write_bump(a, 1.0f);
  write_bump(b, 2.0f);
  const std::string common = "render --backend " + backend + " --dims 8,8,8 --dtype float32 --width 16 --height 12 ";
  auto r = run_volrender(common + "--sequence " + a + " " + b + " --out " + out);
  REQUIRE(r.exit_code == 0);
  const std::string f0 = tmp("seq_0000.pfm"), f1 = tmp("seq_0001.pfm"), single = tmp("seq_single.pfm");
  // Values 0..1 and 0..2: one window [0, 2] for both.
  for (const auto& [file, frame] : {std::pair{a, f0}, std::pair{b, f1}}) {
    INFO(file);
    REQUIRE(run_volrender(common + "--volume " + file + " --range 0,2 --out " + single).exit_code == 0);
    CHECK(vr::test::read_text(frame) == vr::test::read_text(single));
  }
  // Mapped on its own (0..1 -> 0..1) the first file renders brighter: the window is what keeps
  // a series from flickering.
  REQUIRE(run_volrender(common + "--volume " + a + " --out " + single).exit_code == 0);
  CHECK(vr::test::read_text(f0) != vr::test::read_text(single));
  // --range wins over the files' own window.
  REQUIRE(run_volrender(common + "--sequence " + a + " " + b + " --range 0,1 --out " + out).exit_code == 0);
  REQUIRE(run_volrender(common + "--volume " + b + " --range 0,1 --out " + single).exit_code == 0);
  CHECK(vr::test::read_text(f1) == vr::test::read_text(single));
  for (const auto& f : {a, b, f0, f1, single}) std::remove(f.c_str());
}
}  // namespace

TEST_CASE("a sequence renders each file as itself under one value window", "[cli]") {
  check_sequence_matches_single_files("reference");
}

TEST_CASE("a sequence renders each file as itself under one value window on the device", "[device][cli]") {
  check_sequence_matches_single_files("opencl");
}

TEST_CASE("a sequence checks every file before its first frame", "[cli]") {
  const std::string a = tmp("chk_a.raw"), out = tmp("chk.png"), f0 = tmp("chk_0000.png");
  write_bump(a, 1.0f);
  const std::string render = "render --backend reference --width 8 --height 8 --out " + out + " ";
  struct Case {
    std::string args, expect;
  };
  const std::string bucky = VOLRENDER_SOURCE_DIR "/data/derived/bucky_32x32x32.a5.bin",
                    carotid = VOLRENDER_SOURCE_DIR "/data/derived/carotid_76x49x45.a5.bin";
  const Case cases[] = {
      {"--sequence " + bucky + " " + carotid, "dims 76x49x45, not 32x32x32"},
      {"--dims 8,8,8 --dtype float32 --sequence " + a + " /nonexistent/b.raw", "/nonexistent/b.raw"},
      {"--sequence " + bucky + " --frames 3", "excludes"},
      {"--sequence " + bucky + " --volume " + bucky, "excludes"},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const auto r = run_volrender(render + c.args);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK_FALSE(exists(f0));
  }
  // The report's .bin keeps its densities as stored, in a sequence too.
  const std::string single = tmp("chk_single.png");
  REQUIRE(run_volrender(render + "--sequence " + bucky + " " + bucky).exit_code == 0);
  REQUIRE(run_volrender("render --backend reference --width 8 --height 8 --volume " + bucky + " --out " + single).exit_code == 0);
  CHECK(vr::test::read_text(f0) == vr::test::read_text(single));
  CHECK(vr::test::read_text(tmp("chk_0001.png")) == vr::test::read_text(single));
  for (const auto& f : {a, f0, tmp("chk_0001.png"), single}) std::remove(f.c_str());
}

TEST_CASE("a turntable writes one numbered image per frame", "[cli]") {
  const std::string base = tmp("turn.png");
  const std::string render = "render --backend reference --procedural sphere:10 --width 12 --height 12 --frames 3 --orbit 90 --out " + base;
  auto r = run_volrender(render);
  CHECK(r.exit_code == 0);
  CHECK(r.err.empty());  // stderr is no terminal: no progress line
  r = run_volrender(render + " --quiet");
  CHECK(r.err.empty());
  r = run_volrender(render + " --progress");
  CHECK(r.exit_code == 0);
  // One line, rewritten in place per frame: frame k/N, elapsed, ETA.
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("\rframe 3/3  elapsed ") != std::string::npos);
  CHECK(r.err.find("ETA 0.0 s") != std::string::npos);
  CHECK(run_volrender(render + " --progress --quiet").exit_code == 2);
  for (int f = 0; f < 3; ++f) {
    const std::string path = tmp("turn_000" + std::to_string(f) + ".png");
    CHECK(exists(path));
    std::remove(path.c_str());
  }
  CHECK_FALSE(exists(base));
}

TEST_CASE("bench writes the documented JSON figures, consistent with each other", "[device][cli]") {
  const std::string json = tmp("bench.json"), bare = tmp("bench_noref.json");
  auto r = run_volrender("bench --procedural plume:32 --width 32 --height 24 --runs 3 --warmup 1 --reference-runs 2 "
                         "--shadows volume --json " + json);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("ray march kernel") != std::string::npos);
  CHECK(r.out.find("light volume") != std::string::npos);
  const auto j = nlohmann::json::parse(vr::test::read_text(json));
  for (const char* key : {"frame_ms_median", "frame_ms_min", "reference_frame_ms", "reference_frame_ms_min",
                          "speedup_vs_reference", "speedup_vs_reference_min", "samples_per_second"}) {
    INFO(key);
    REQUIRE(j.contains(key));
    CHECK(j[key].get<double>() > 0.0);
  }
  CHECK(j["frame_ms_min"].get<double>() <= j["frame_ms_median"].get<double>());
  CHECK(j["speedup_vs_reference"].get<double>() ==
        Approx(j["reference_frame_ms"].get<double>() / j["frame_ms_median"].get<double>()));
  // Counted, not estimated: samples per second is the frame's count over its median time, and
  // the device and the reference march the same primary samples (up to a few on cell faces).
  const double primary = j["samples"]["primary"].get<double>(), shadow = j["samples"]["shadow"].get<double>();
  CHECK(primary > 0);
  CHECK(j["samples_per_second"].get<double>() == Approx((primary + shadow) / (j["frame_ms_median"].get<double>() * 1e-3)));
  CHECK(j["reference_samples"]["primary"].get<double>() == Approx(primary).epsilon(0.001));
  CHECK(j["kernels"]["light_volume_ms"].get<double>() > 0.0);
  CHECK(j["kernels"]["leap_codes_host_ms"].get<double>() > 0.0);  // made once, by the warm-up frame
  CHECK(j["scene"]["shadows"] == "volume");
  r = run_volrender("bench --procedural plume:32 --width 32 --height 24 --runs 1 --warmup 0 --no-reference --json " + bare);
  REQUIRE(r.exit_code == 0);
  const auto k = nlohmann::json::parse(vr::test::read_text(bare));
  CHECK(k["reference_frame_ms"].is_null());
  CHECK(k["speedup_vs_reference"].is_null());
  CHECK(k["kernels"]["light_volume_ms"].is_null());
  for (const auto& f : {json, bare}) std::remove(f.c_str());
}
