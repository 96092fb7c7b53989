// Failure paths of the device layer and of output files, each with its documented exit code
// (host/util/error.h, docs/reliability.md): no OpenCL platform, a device that does not exist, a
// volume beyond the device's largest allocation, an unwritable output, Ctrl-C; none leaves an
// output or temporary file behind. Also replays the fuzzers' regression inputs
// (tests/fuzz/regressions/) through the same harness the fuzzers use. (A kernel build failure,
// exit 4, is tested in test_cli.cpp.)
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "device_fixture.h"
#include "run_cli.h"
#include "tests/fuzz/fuzz_volume.h"
#include "temp_dir.h"

using vr::test::interrupt_volrender;
using vr::test::line_count;
using vr::test::run_volrender;
namespace fs = std::filesystem;

namespace {

using vr::test::TempDir;


// The ICD loader (ocl-icd) reads its vendor files from OCL_ICD_VENDORS instead of
// /etc/OpenCL/vendors when it is set; an empty OCL_ICD_FILENAMES adds none.
const std::string kNoPlatform = "OCL_ICD_VENDORS=/nonexistent OCL_ICD_FILENAMES=";

}  // namespace

TEST_CASE("no OpenCL platform: exit 3 with how to install PoCL or use the reference backend", "[cli][failure]") {
  for (const std::string cmd : {"info --procedural sphere:8", "slice --procedural sphere:8 --out /nonexistent/x.png",
                                "render --procedural sphere:8 --width 8 --height 8 --out /nonexistent/x.png"}) {
    INFO(cmd);
    const auto r = run_volrender(cmd, kNoPlatform);
    CHECK(r.exit_code == vr::kExitNoDevice);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.rfind("volrender: error: no OpenCL platform", 0) == 0);
    CHECK(r.err.find("pocl-opencl-icd") != std::string::npos);
    CHECK(r.err.find("--backend reference") != std::string::npos);
  }
  // The advice works: the reference backend needs no platform.
  TempDir dir;
  auto r = run_volrender("info --procedural sphere:8 --backend reference", kNoPlatform);
  CHECK(r.exit_code == 0);
  r = run_volrender("render --procedural sphere:8 --width 8 --height 8 --backend reference --out " + (dir / "ref.png"),
                    kNoPlatform);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir / "ref.png"));
  // `devices` fails the same way: nothing on stdout, one line saying what to install.
  r = run_volrender("devices", kNoPlatform);
  CHECK(r.exit_code == vr::kExitNoDevice);
  CHECK(r.out.empty());
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("pocl-opencl-icd") != std::string::npos);
}

TEST_CASE("a platform or device that does not exist: exit 3 with one line, no output", "[device][cli][failure]") {
  TempDir dir;
  const std::string out = dir / "x.png";
  struct Case {
    std::string args, env, expect;
  };
  const Case cases[] = {
      {"slice --procedural sphere:8 --device 99 --out " + out, "", "out of range"},
      {"slice --procedural sphere:8 --out " + out, "VOLRENDER_DEVICE=99", "out of range"},
      {"slice --procedural sphere:8 --platform 99 --out " + out, "", "platform index 99 does not exist"},
      {"render --procedural sphere:8 --width 8 --height 8 --device 99 --out " + out, "", "out of range"},
      {"render --procedural sphere:8 --width 8 --height 8 --device no-such-device --out " + out, "", "no OpenCL device matches"},
  };
  for (const auto& c : cases) {
    INFO(c.env << " volrender " << c.args);
    const auto r = run_volrender(c.args, c.env);
    CHECK(r.exit_code == vr::kExitNoDevice);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(r.err.find("volrender devices") != std::string::npos);
  }
  CHECK(dir.entries().empty());
}

// PoCL's POCL_MEMORY_LIMIT=1 (GiB) makes its device report 1 GiB of global memory and a largest
// allocation of 256 MiB: a 257^3 volume's gradient+density buffer (16 B per voxel, 259 MiB) no
// longer fits, and vr::cl::Buffer refuses it before asking the driver. Where gradients are
// stored by request (slice, --gradients stored) that is exit 5; by default (auto) the renderer
// computes them on the fly instead and the frame renders.
// Tagged [pocl]: scripts/gpu_check.sh leaves it out on a machine whose only driver is a GPU's.
TEST_CASE("a volume beyond the device's largest allocation: exit 5 before allocating, no output", "[device][cli][failure][pocl]") {
  const std::string env = "POCL_MEMORY_LIMIT=1 VOLRENDER_PLATFORM=pocl";
  const auto devices = run_volrender("devices", env);
  REQUIRE(devices.exit_code == 0);
  INFO("this test needs PoCL (pocl-opencl-icd): it shrinks PoCL's device with POCL_MEMORY_LIMIT");
  REQUIRE(devices.out.find("max_allocation_mib: 256.0") != std::string::npos);

  TempDir dir;
  for (const std::string& cmd : std::vector<std::string>{"slice --procedural sphere:257 --out " + (dir / "s.png"),
                                "render --procedural sphere:257 --gradients stored --width 8 --height 8 --out " + (dir / "r.png")}) {
    INFO(cmd);
    const auto r = run_volrender(cmd, env);
    CHECK(r.exit_code == vr::kExitDeviceLimit);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find("but the device's largest allocation is 256.0 MiB") != std::string::npos);
    CHECK(r.err.find("CL_") == std::string::npos);  // refused by us, not a driver status
  }
  CHECK(dir.entries().empty());
  // Just below the limit the same device takes it.
  CHECK(run_volrender("slice --procedural sphere:160 --out " + (dir / "s.png"), env).exit_code == 0);
  fs::remove(dir / "s.png");
  // Automatic storage: the same volume with 4 bytes a voxel.
  const auto fly = run_volrender("bench --procedural sphere:257 --width 8 --height 8 --runs 1 --warmup 0 --no-reference", env);
  CHECK(fly.exit_code == 0);
  CHECK(fly.out.find("gradients on the fly") != std::string::npos);
  CHECK(run_volrender("render --procedural sphere:257 --width 8 --height 8 --out " + (dir / "r.png"), env).exit_code == 0);
  CHECK(fs::exists(dir / "r.png"));
  CHECK(run_volrender("info --procedural sphere:257", env).exit_code == 0);
}

TEST_CASE("a volume beyond the device's 3-D image limit: exit 5 with one line, no output", "[device][cli][failure]") {
  TempDir dir;
  // One texel wider than the 3-D image width of the device the volrender runs pick (the same
  // selection, VOLRENDER_PLATFORM included, as the test fixture's).
  const auto& dev = vr::test::device_context().device();
  INFO("device " << dev.name << ", image3d_max width " << dev.image3d_max[0]);
  const long width = dev.image_support ? long(dev.image3d_max[0]) + 1 : 8;
  REQUIRE(width < 100000);  // a raw file of width x 2 x 2 floats stays small
  const fs::path raw = dir.path / "long.raw";
  {
    std::ofstream f(raw, std::ios::binary);
    const std::vector<float> values(size_t(width) * 4, 0.5f);
    f.write(reinterpret_cast<const char*>(values.data()), std::streamsize(values.size() * sizeof(float)));
  }
  const std::string volume = "--volume " + raw.string() + " --dims " + std::to_string(width) + ",2,2 --dtype float32";
  const auto r = run_volrender("render " + volume + " --density-fetch image --width 8 --height 8 --out " + (dir / "r.png"));
  CHECK(r.exit_code == vr::kExitDeviceLimit);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("density image") != std::string::npos);
  CHECK(!fs::exists(dir / "r.png"));
  // The buffer takes the same volume.
  CHECK(run_volrender("render " + volume + " --density-fetch buffer --width 8 --height 8 --out " + (dir / "r.png")).exit_code == 0);
}

TEST_CASE("an unwritable output: exit 2 with one line, no file and no temporary left", "[cli][failure]") {
  // Missing folder, on both backends' write paths (PNG slice, PNG and PFM render).
  for (const std::string cmd : {"slice --procedural sphere:8 --backend reference --out /nonexistent/dir/x.png",
                                "render --procedural sphere:8 --width 8 --height 8 --backend reference --out /nonexistent/dir/x.png",
                                "render --procedural sphere:8 --width 8 --height 8 --backend reference --out /nonexistent/dir/x.pfm"}) {
    INFO(cmd);
    const auto r = run_volrender(cmd);
    CHECK(r.exit_code == vr::kExitBadInput);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find("/nonexistent/dir/x.") != std::string::npos);
    CHECK(r.err.find("cannot write") != std::string::npos);
    CHECK_FALSE(fs::exists("/nonexistent/dir"));
  }
  // The temporary file is written, but renaming it onto a folder fails: it must be removed.
  TempDir dir;
  fs::create_directory(dir / "taken.png");
  auto r = run_volrender("slice --procedural sphere:8 --backend reference --out " + (dir / "taken.png"));
  CHECK(r.exit_code == vr::kExitBadInput);
  CHECK(line_count(r.err) == 1);
  CHECK(dir.entries() == std::vector<std::string>{"taken.png"});
  // An output path that is itself below a regular file.
  { std::ofstream(dir / "file") << "x"; }
  r = run_volrender("render --procedural sphere:8 --width 8 --height 8 --backend reference --out " + (dir / "file") + "/x.png");
  CHECK(r.exit_code == vr::kExitBadInput);
  CHECK(line_count(r.err) == 1);
  fs::remove(dir / "file");
  fs::remove(dir / "taken.png");
  CHECK(dir.entries().empty());
}

TEST_CASE("Ctrl-C during a render: exit 130, no output and no temporary left", "[device][cli][failure]") {
  TempDir dir;
  const std::string out = dir / "big.png";
  // 64 tiles of 256x256, each heavy (fine steps, shadow rays), and the interrupt sent once the
  // progress line (forced: stderr is a file) shows the tile loop running: mid-render on a fast GPU as on two CPU cores (a
  // fixed delay let a fast device finish first). The wait gives up after 60 s.
  const std::string err_path = dir / "err";
  CHECK(interrupt_volrender("render --width 2048 --height 2048 --dt 0.001 --shadows rays --shadow-dt 0.005 "
                            "--progress --out '" + out + "'", err_path, "rendering:") == vr::kExitInterrupted);
  const std::string err = vr::test::read_text(dir / "err");
  CHECK(err.find("volrender: error: interrupted") != std::string::npos);
  fs::remove(dir / "err");
  CHECK(dir.entries().empty());
}

// Every input that once crashed a fuzzer (tests/fuzz/regressions/TARGET/*) goes through the fuzz
// harness again: a regression aborts this test (and the ASan/UBSan build reports memory errors).
TEST_CASE("fuzzer regression inputs load or fail cleanly", "[failure][fuzz]") {
  const fs::path root = fs::path(VOLRENDER_SOURCE_DIR) / "tests" / "fuzz" / "regressions";
  vr::fuzz::Scratch scratch;
  int replayed = 0;
  if (fs::is_directory(root))
    for (const auto& target : fs::directory_iterator(root)) {
      if (!target.is_directory()) continue;
      const std::string ext = target.path().filename().string();
      for (const auto& f : fs::directory_iterator(target.path())) {
        INFO(f.path().string());
        std::ifstream in(f.path(), std::ios::binary);
        const std::vector<char> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
        try {
          vr::fuzz::fuzz_volume(scratch, ext, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
        } catch (const std::exception& e) {
          FAIL_CHECK(e.what());  // the bug the input once found is back (or was never fixed)
        }
        ++replayed;
      }
    }
  // A replay that finds nothing (the folder moved, renamed, or emptied) proves nothing: fail.
  INFO(replayed << " regression inputs replayed from " << root.string());
  CHECK(replayed > 0);
}
