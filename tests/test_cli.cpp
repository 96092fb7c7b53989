// Command-line behaviour of the foundation subcommands: output keys, usage errors, device choice,
// kernel build failures.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "run_cli.h"

using vr::test::line_count;
using vr::test::run_volrender;

TEST_CASE("version flag and usage errors", "[cli]") {
  auto r = run_volrender("--version");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("volrender 0.") != std::string::npos);
  r = run_volrender("info --procedural sphere --no-such-flag");
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  // Genuinely wrong arguments stay usage errors: a stray positional, an option without its value.
  for (const char* args : {"info extra.nrrd", "info --volume", "info --procedural", "info --volume a.nrrd --procedural sphere"}) {
    INFO(args);
    r = run_volrender(args);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
  }
  r = run_volrender("info --procedural cube");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("unknown procedural volume 'cube'") != std::string::npos);
  r = run_volrender("info --procedural sphere --backend cuda");
  CHECK(r.exit_code == 2);
}

TEST_CASE("info with no volume describes the default scene render uses then", "[cli]") {
  const auto r = run_volrender("info --backend reference");
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  CHECK(r.out.find("source: default scene (data/smoke_plume.nrrd, embedded)\n") != std::string::npos);
  CHECK(r.out.find("dims: 96 144 96\n") != std::string::npos);
  CHECK(r.out.find("mapping: window [0, 65535] -> [0, 1], clamped\n") != std::string::npos);  // as stored: uint16 / 65535
  // The embedded file itself, read from data/: the same grid and densities.
  const auto file = run_volrender("info --backend reference --volume '" VOLRENDER_SOURCE_DIR "/data/smoke_plume.nrrd'");
  REQUIRE(file.exit_code == 0);
  const auto line = [](const std::string& out, const std::string& key) {
    const size_t at = out.find("\n" + key + ": ");
    return at == std::string::npos ? std::string() : out.substr(at + 1, out.find('\n', at + 1) - at - 1);
  };
  for (const char* key : {"dims", "spacing", "origin", "world_box", "density_range", "max_gradient_norm"}) {
    INFO(key);
    CHECK(!line(r.out, key).empty());
    CHECK(line(r.out, key) == line(file.out, key));
  }
}

TEST_CASE("info prints the documented keys on the reference backend", "[cli]") {
  const auto r = run_volrender("info --procedural linear:9 --backend reference");
  REQUIRE(r.exit_code == 0);
  for (const char* key : {"dims: 9 9 9\n", "spacing: 0.125 0.125 0.125\n", "world_box: 1 1 1\n", "range: 0 1\n",
                          "max_gradient_norm: 0.6164414", "backend: reference\n", "device: "})
    CHECK(r.out.find(key) != std::string::npos);
}

TEST_CASE("info agrees between backends and names the device", "[device][cli]") {
  const auto ref = run_volrender("info --volume '" VOLRENDER_SOURCE_DIR "/data/derived/ironProt_68x68x68.a5.bin' --backend reference");
  const auto dev = run_volrender("info --volume '" VOLRENDER_SOURCE_DIR "/data/derived/ironProt_68x68x68.a5.bin' --backend opencl");
  REQUIRE(ref.exit_code == 0);
  REQUIRE(dev.exit_code == 0);
  auto value = [](const std::string& out, const std::string& key) {
    const auto p = out.find(key + ": ");
    REQUIRE(p != std::string::npos);
    return out.substr(p + key.size() + 2, out.find('\n', p) - p - key.size() - 2);
  };
  CHECK(value(ref.out, "dims") == value(dev.out, "dims"));
  const double gr = std::stod(value(ref.out, "max_gradient_norm")), gd = std::stod(value(dev.out, "max_gradient_norm"));
  CHECK(std::fabs(gr - gd) <= 1e-5 * gr);
  CHECK(value(dev.out, "backend") == "opencl");
  CHECK(value(dev.out, "device").find("(") != std::string::npos);
}

TEST_CASE("device selection errors exit 3 with one line", "[device][cli]") {
  auto r = run_volrender("info --procedural sphere:8 --device 99");
  CHECK(r.exit_code == 3);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("out of range") != std::string::npos);
  r = run_volrender("info --procedural sphere:8", "VOLRENDER_PLATFORM=no-such-platform");
  CHECK(r.exit_code == 3);
  CHECK(r.err.find("no OpenCL platform matches") != std::string::npos);
  r = run_volrender("devices");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("compute_units: ") != std::string::npos);
  CHECK(r.out.find("max_allocation_mib: ") != std::string::npos);
}

TEST_CASE("a kernel that fails to build prints its log and exits 4", "[device][cli]") {
  const std::string dir = "/tmp/vr_bad_kernels_" + std::to_string(::getpid());
  REQUIRE(std::system(("mkdir -p " + dir + " && cp '" VOLRENDER_SOURCE_DIR "'/kernels/* " + dir +
                       " && printf 'this is not OpenCL C;\\n' >> " + dir + "/gradient.cl").c_str()) == 0);
  const auto r = run_volrender("info --procedural sphere:8", "VOLRENDER_KERNEL_DIR=" + dir);
  CHECK(r.exit_code == 4);
  CHECK(r.err.find("kernel build failed") != std::string::npos);
  CHECK(r.err.find("build log") != std::string::npos);
  CHECK(r.err.find("gradient.cl") != std::string::npos);
  std::system(("rm -rf " + dir).c_str());
}

TEST_CASE("procedural volumes over --max-voxels are refused before they are generated", "[cli]") {
  const auto r = run_volrender("info --procedural sphere:1024 --max-voxels 1000 --backend reference");
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("exceeds the limit of 1000") != std::string::npos);
  CHECK(run_volrender("info --procedural plume:64 --max-voxels 65536 --backend reference").exit_code == 0);  // 32x64x32
}
