// Command-line outputs for pipelines: video of an orbit and of a time series through ffmpeg
// (frame count, size, rate, PSNR of the decoded frames against the PNGs), Ctrl-C and encoder
// failures leaving no file, the missing-encoder errors, EXR/depth outputs and every bad value.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "png_read.h"
#include "run_cli.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using vr::test::interrupt_volrender;
using vr::test::line_count;
using vr::test::run_volrender;

namespace {

using vr::test::TempDir;


// Runs a shell command, returns its stdout.
std::string capture(const std::string& cmd) {
  std::string out;
  std::FILE* p = ::popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buffer[4096];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof(buffer), p)) > 0) out.append(buffer, n);
  ::pclose(p);
  return out;
}

// ffprobe's key=value lines of the first video stream (frames counted by decoding).
std::string probe(const std::string& video) {
  return capture("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                 "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_read_frames -of default=nw=1 '" + video + "'");
}

// PSNR in dB of two 8-bit buffers.
double psnr(const unsigned char* a, const std::vector<uint16_t>& b, size_t n) {
  double se = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = double(a[i]) - double(b[i]);
    se += d * d;
  }
  const double mse = se / double(n);
  return mse == 0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

void write_executable(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  ::chmod(path.c_str(), 0755);
}

}  // namespace

TEST_CASE("a 24-frame orbit to MP4: 24 frames at 128x128 and 24 fps, decoded frames >= 35 dB against the PNGs",
          "[cli][video]") {
  TempDir dir;
  const std::string out = dir / "turn.mp4";
  const auto r = run_volrender("render --backend reference --procedural sphere:24 --classifier tf --width 128 --height 128 "
                               "--frames 24 --orbit 360 --keep-frames --out " + out);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  const std::string info = probe(out);
  INFO(info);
  for (const char* key : {"codec_name=h264\n", "pix_fmt=yuv420p\n", "width=128\n", "height=128\n", "r_frame_rate=24/1\n",
                          "nb_read_frames=24\n"})
    CHECK(info.find(key) != std::string::npos);
  const std::string raw = capture("ffmpeg -v error -i '" + out + "' -f rawvideo -pix_fmt rgb24 pipe:1");
  const size_t frame = 128 * 128 * 3;
  REQUIRE(raw.size() == 24 * frame);
  double worst = 1e9;
  for (int f = 0; f < 24; ++f) {
    char name[32];
    std::snprintf(name, sizeof(name), "turn_%04d.png", f);
    const auto png = vr::test::read_png(dir / name);
    REQUIRE(png.samples.size() == frame);
    worst = std::min(worst, psnr(reinterpret_cast<const unsigned char*>(raw.data()) + size_t(f) * frame, png.samples, frame));
  }
  INFO("worst frame PSNR " << worst << " dB");
  CHECK(worst >= 35.0);
  // The video and the 24 kept frames, no temporary.
  CHECK(dir.entries().size() == 25);
}

TEST_CASE("a sequence to WebM (VP9), an odd size padded to even, --fps and --crf", "[cli][video]") {
  TempDir dir;
  // Three 8^3 float32 files: a bump growing with the step.
  std::vector<std::string> files;
  for (int step = 1; step <= 3; ++step) {
    std::vector<float> v;
    for (int k = 0; k < 8; ++k)
      for (int j = 0; j < 8; ++j)
        for (int i = 0; i < 8; ++i) {
          const float rr = std::sqrt(float((i - 4) * (i - 4) + (j - 4) * (j - 4) + (k - 4) * (k - 4)));
          v.push_back(float(step) * std::max(0.0f, 1.0f - rr / 4.0f));
        }
    files.push_back(dir / ("step_" + std::to_string(step) + ".raw"));
    std::ofstream(files.back(), std::ios::binary).write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * 4));
  }
  const std::string out = dir / "series.webm";
  const auto r = run_volrender("render --backend reference --dims 8,8,8 --dtype float32 --width 15 --height 11 --fps 10 "
                               "--crf 40 --sequence " + files[0] + " " + files[1] + " " + files[2] + " --out " + out);
  REQUIRE(r.exit_code == 0);
  const std::string info = probe(out);
  INFO(info);
  for (const char* key : {"codec_name=vp9\n", "width=16\n", "height=12\n", "r_frame_rate=10/1\n", "nb_read_frames=3\n"})
    CHECK(info.find(key) != std::string::npos);
  CHECK(dir.entries().size() == 4);  // three volumes and the video
}

TEST_CASE("Ctrl-C during encoding: exit 130, the encoder stopped, no video and no temporary", "[cli][video][failure]") {
  TempDir dir;
  const std::string out = dir / "long.mp4", err_path = dir / "err";
  // Thousands of frames; the interrupt goes once the progress line shows encoding under way.
  CHECK(interrupt_volrender("render --backend reference --procedural sphere:16 --width 64 --height 64 --frames 20000 "
                            "--progress --out '" + out + "'", err_path, "frame 3/") == 130);
  const std::string err = vr::test::read_text(err_path);
  CHECK(err.find("volrender: error: interrupted") != std::string::npos);
  fs::remove(err_path);
  CHECK(dir.entries().empty());
  // No ffmpeg of ours outlives it (it ran in its own process group, which a terminal's Ctrl-C
  // would not reach).
  // ("long[.]mp4" matches ffmpeg's arguments, not this pgrep's own command line.)
  CHECK(capture("pgrep -f -- '" + dir.path.filename().string() + "/long[.]mp4' || true").empty());
}

TEST_CASE("a missing ffmpeg or encoder is exit 2 naming the package; a failing encoder leaves no file", "[cli][video]") {
  TempDir dir;
  const std::string out = dir / "v.mp4";
  const std::string render = "render --backend reference --procedural sphere:8 --width 8 --height 8 --frames 2 --out " + out;
  struct Case {
    std::string env, expect;
  };
  const std::string no_x264 = dir / "ffmpeg-no-x264";
  write_executable(no_x264, "#!/bin/sh\necho ' V....D mpeg4                MPEG-4 part 2'\n");
  const Case cases[] = {
      {"VOLRENDER_FFMPEG=" + (dir / "no-such-ffmpeg"), "Debian package ffmpeg"},
      {"PATH=" + (dir / "empty-bin"), "Debian package ffmpeg"},
      {"VOLRENDER_FFMPEG=" + no_x264, "has no libx264 encoder"},
  };
  for (const auto& c : cases) {
    INFO(c.env);
    const auto r = run_volrender(render, c.env);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // An encoder that starts and then fails: exit 70 (an unexpected failure, not the input's; exit
  // 1 is compare's "out of tolerance" only) with its message, no partial video.
  const std::string failing = dir / "ffmpeg-failing";
  write_executable(failing, "#!/bin/sh\ncase \"$*\" in *-encoders*) echo ' V....D libx264  H.264';; "
                            "*) cat >/dev/null; echo 'disk on fire' >&2; exit 1;; esac\n");
  const auto r = run_volrender(render, "VOLRENDER_FFMPEG=" + failing);
  CHECK(r.exit_code == 70);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("disk on fire") != std::string::npos);
  fs::remove(no_x264);
  fs::remove(failing);
  CHECK(dir.entries().empty());
}

TEST_CASE("EXR and depth outputs from the command line", "[cli][exr][depth]") {
  TempDir dir;
  const std::string base = "render --backend reference --procedural sphere:16 --width 20 --height 16 ";
  auto r = run_volrender(base + "--out " + (dir / "a.exr") + " --exr-type float");
  CHECK(r.exit_code == 0);
  r = run_volrender(base + "--out " + (dir / "a.pfm") + " --depth " + (dir / "d.pfm"));
  CHECK(r.exit_code == 0);
  const std::string exr_z = capture("exrheader '" + (dir / "a.exr") + "'");
  CHECK(exr_z.find("Z, 32-bit floating-point") != std::string::npos);
  CHECK(exr_z.find("R, 32-bit floating-point") != std::string::npos);
  r = run_volrender(base + "--frames 2 --out " + (dir / "t.png") + " --bit-depth 16 --depth " + (dir / "td.pfm"));
  CHECK(r.exit_code == 0);
  for (const char* f : {"t_0000.png", "t_0001.png", "td_0000.pfm", "td_0001.pfm"}) CHECK(fs::exists(dir / f));
  CHECK(vr::test::read_png(dir / "t_0001.png").bit_depth == 16);
}

TEST_CASE("bad output values: exit 2 with one line and no file", "[cli][video]") {
  TempDir dir;
  const std::string base = "render --backend reference --procedural sphere:8 --width 8 --height 8 ";
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"--bit-depth 12 --out x.png", "--bit-depth"},
      {"--exr-type double --out x.exr", "--exr-type"},
      {"--depth-threshold 0 --out x.exr", "--depth-threshold"},
      {"--depth-threshold 1.5 --out x.exr", "--depth-threshold"},
      {"--depth-threshold 0.995 --out x.exr", "--early-termination"},
      {"--composite backward --out x.exr", "--composite forward"},
      {"--depth d.png --out x.pfm", "one-channel .pfm"},
      {"--out x.gif", "unknown output format"},
      {"--out x.mp4", "needs --frames"},
      {"--frames 2 --fps 0 --out x.mp4", "--fps"},
      {"--frames 2 --fps 1000 --out x.mp4", "--fps"},
      {"--frames 2 --crf 52 --out x.mp4", "[0, 51]"},
      {"--frames 2 --crf 64 --out x.webm", "[0, 63]"},
      {"--frames 2 --crf -1 --out x.webm", "[0, 63]"},
      {"--fps 24 --out x.png", "need a video --out"},
      {"--keep-frames --out x.png", "need a video --out"},
      {"--progress --quiet --out x.png", "excludes"},
      {"--frames 2 --out /nonexistent-dir/x.mp4", "/nonexistent-dir/x.mp4"},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    std::string args = c.args;
    const auto at = args.find(" x.");
    if (at != std::string::npos) args.replace(at + 1, 1, dir / "x");
    const auto d = args.find("--depth d.");
    if (d != std::string::npos) args.replace(d + 8, 1, dir / "d");
    const auto r = run_volrender(base + args);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(dir.entries().empty());
  }
}
