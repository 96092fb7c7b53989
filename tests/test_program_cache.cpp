// The kernel binary cache (host/cl/program_cache.h): its hash, key, entry format and location, and
// on the device that a cached program runs like a compiled one, that options and defines get their
// own entries, that corrupt, foreign or refused entries fall back to a source build and are
// repaired, that an unwritable directory or VOLRENDER_CACHE_DIR=off still builds and writes nothing.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <sys/stat.h>
#include <unistd.h>

#include "cl/program_cache.h"
#include "cl/runtime.h"
#include "device_fixture.h"
#include "quirks.h"
#include "temp_dir.h"

namespace fs = std::filesystem;
using vr::cl::CacheEntry;
using vr::cl::Program;

namespace {

using vr::test::TempDir;


// Sets (or, with nullopt, unsets) an environment variable for one scope.
struct ScopedEnv {
  std::string name;
  std::optional<std::string> saved;
  ScopedEnv(const char* n, const std::optional<std::string>& value) : name(n) {
    if (const char* v = std::getenv(n)) saved = v;
    if (value)
      ::setenv(n, value->c_str(), 1);
    else
      ::unsetenv(n);
  }
  ~ScopedEnv() {
    if (saved)
      ::setenv(name.c_str(), saved->c_str(), 1);
    else
      ::unsetenv(name.c_str());
  }
};

// Every regular file below `dir` (entries and stray temporaries alike).
std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file()) out.push_back(e.path());
  return out;
}

std::vector<unsigned char> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const fs::path& p, const std::vector<unsigned char>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  REQUIRE(out.good());
}

// A tiny program of our own (not from kernels/, so the test does not follow their edits), with
// transcendental maths so that the compiled code matters to the result.
const char* kProbeSource = R"CL(
#ifndef SHIFT
#define SHIFT 0.0f
#endif
__kernel void cache_probe(__global float* out, const uint n) {
  const uint i = get_global_id(0);
  if (i >= n) return;
  const float x = (float)i * 0.01f + SHIFT;
  out[i] = sin(x) * exp(-x) + sqrt(x + 1.0f);
}
)CL";

constexpr cl_uint kProbeN = 256;

std::vector<float> run_probe(const vr::cl::Context& ctx, const Program& program) {
  vr::cl::Kernel k(program, "cache_probe");
  vr::cl::Buffer out(ctx, kProbeN * sizeof(float));
  k.set_arg(0, out);
  k.set_arg(1, kProbeN);
  const size_t global = kProbeN;
  k.launch(ctx, 1, &global, nullptr);
  std::vector<float> got(kProbeN);
  out.read(ctx, got.data(), got.size() * sizeof(float));
  return got;
}

// The probe's values agree with the host's maths for this shift (it really ran).
void check_probe(const std::vector<float>& got, float shift) {
  for (cl_uint i = 0; i < kProbeN; i += 17) {
    const double x = double(float(i) * 0.01f + shift);
    INFO("probe entry " << i);
    CHECK(got[i] == Approx(std::sin(x) * std::exp(-x) + std::sqrt(x + 1.0)).epsilon(1e-4));
  }
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

fs::path only_entry(const TempDir& dir) {
  const auto files = files_in(dir.path);
  REQUIRE(files.size() == 1);
  CHECK(files[0].extension() == ".bin");
  return files[0];
}

}  // namespace

TEST_CASE("SHA-256 matches the FIPS 180-4 test vectors, in one piece or streamed", "[cache]") {
  using vr::cl::to_hex;
  using vr::cl::internal::sha256;
  CHECK(to_hex(sha256("")) == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(to_hex(sha256("abc")) == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two_blocks = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  CHECK(to_hex(sha256(two_blocks)) == "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string million(1000000, 'a');
  CHECK(to_hex(sha256(million)) == "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Uneven pieces that straddle block boundaries give the same digest.
  vr::cl::internal::Sha256 h;
  for (size_t at = 0, step = 1; at < million.size(); at += step, step = step * 3 % 1000 + 1)
    h.update(million.data() + at, std::min(step, million.size() - at));
  CHECK(h.finish() == sha256(million));
}

TEST_CASE("the cache key changes with the source, the options and the device, and keeps fields apart", "[cache]") {
  using vr::cl::program_cache_key;
  const auto base = program_cache_key("PoCL\n3.1\ncpu\n1.2\n3.1", "-cl-std=CL1.2 ", "kernel text");
  CHECK(base == program_cache_key("PoCL\n3.1\ncpu\n1.2\n3.1", "-cl-std=CL1.2 ", "kernel text"));
  CHECK(base != program_cache_key("PoCL\n3.1\ncpu\n1.2\n3.2", "-cl-std=CL1.2 ", "kernel text"));
  CHECK(base != program_cache_key("PoCL\n3.1\ncpu\n1.2\n3.1", "-cl-std=CL1.2 -DX", "kernel text"));
  CHECK(base != program_cache_key("PoCL\n3.1\ncpu\n1.2\n3.1", "-cl-std=CL1.2 ", "kernel text "));
  CHECK(program_cache_key("a", "bc", "") != program_cache_key("ab", "c", ""));
  CHECK(vr::cl::cache_entry_path("/d", base) == "/d/" + vr::cl::to_hex(base) + ".bin");
  CHECK(vr::cl::to_hex(base).size() == 64);
}

TEST_CASE("the cache directory: VOLRENDER_CACHE_DIR, XDG_CACHE_HOME, HOME, or off", "[cache]") {
  using vr::cl::program_cache_dir;
  ScopedEnv own("VOLRENDER_CACHE_DIR", std::nullopt);
  ScopedEnv xdg("XDG_CACHE_HOME", std::nullopt);
  ScopedEnv home("HOME", std::string("/home/u"));
  CHECK(program_cache_dir() == "/home/u/.cache/volrender/kernels");
  {
    ScopedEnv x("XDG_CACHE_HOME", std::string("/xdg"));
    CHECK(program_cache_dir() == "/xdg/volrender/kernels");
    ScopedEnv o("VOLRENDER_CACHE_DIR", std::string("/mine"));
    CHECK(program_cache_dir() == "/mine");
    ScopedEnv off("VOLRENDER_CACHE_DIR", std::string("off"));
    CHECK(program_cache_dir().empty());
  }
  {
    // Empty variables count as unset; a relative XDG_CACHE_HOME is invalid (XDG spec).
    ScopedEnv o("VOLRENDER_CACHE_DIR", std::string(""));
    ScopedEnv x("XDG_CACHE_HOME", std::string("relative"));
    CHECK(program_cache_dir() == "/home/u/.cache/volrender/kernels");
  }
  ScopedEnv no_home("HOME", std::nullopt);
  CHECK(program_cache_dir().empty());
}

TEST_CASE("cache entries round-trip; truncated, altered or misplaced files are rejected", "[cache]") {
  TempDir dir;
  CacheEntry entry;
  entry.key = vr::cl::internal::sha256("some key");
  for (int i = 0; i < 1000; ++i) entry.binary.push_back(static_cast<unsigned char>(i * 7));
  const std::string path = (dir.path / "sub" / "dir" / "e.bin").string();  // directories are created
  REQUIRE(vr::cl::write_cache_entry(path, entry));
  CHECK(files_in(dir.path).size() == 1);  // no temporary left behind
  auto back = vr::cl::read_cache_entry(path);
  REQUIRE(back);
  CHECK(back->key == entry.key);
  CHECK(back->binary == entry.binary);

  const auto good = read_bytes(path);
  CHECK(good.size() == 88 + entry.binary.size());
  // Cut anywhere, in the header or the payload.
  for (size_t keep : {size_t(0), size_t(7), size_t(87), size_t(88), good.size() - 1}) {
    write_bytes(path, std::vector<unsigned char>(good.begin(), good.begin() + std::ptrdiff_t(keep)));
    INFO("truncated to " << keep);
    CHECK(!vr::cl::read_cache_entry(path));
  }
  // One flipped byte anywhere but the key (whose check is the caller's) makes the file invalid.
  for (size_t at : {size_t(0), size_t(9), size_t(13), size_t(17), size_t(60), size_t(88), good.size() - 1}) {
    auto bad = good;
    bad[at] ^= 0x40;
    write_bytes(path, bad);
    INFO("byte " << at << " flipped");
    CHECK(!vr::cl::read_cache_entry(path));
  }
  // Extra bytes after the payload.
  auto longer = good;
  longer.push_back(0);
  write_bytes(path, longer);
  CHECK(!vr::cl::read_cache_entry(path));
  CHECK(!vr::cl::read_cache_entry((dir.path / "missing.bin").string()));

  // Writing below a regular file fails quietly (as root, too, unlike a read-only directory).
  write_bytes(dir.path / "plain", {1, 2, 3});
  CHECK_FALSE(vr::cl::write_cache_entry((dir.path / "plain" / "x" / "e.bin").string(), entry));
}

TEST_CASE("a program built twice comes from the cache the second time and computes the same", "[device][cache]") {
  const auto& ctx = vr::test::device_context();
  TempDir dir;
  const Program first = Program::from_source(ctx, kProbeSource, "", dir.str());
  CHECK_FALSE(first.from_cache());
  const auto path = only_entry(dir);
  REQUIRE(vr::cl::read_cache_entry(path.string()));

  const Program second = Program::from_source(ctx, kProbeSource, "", dir.str());
  CHECK(second.from_cache());
  const auto a = run_probe(ctx, first), b = run_probe(ctx, second);
  check_probe(a, 0.0f);
  CHECK(same_bits(a, b));
  CHECK(files_in(dir.path).size() == 1);
}

TEST_CASE("different defines and options get different cache entries", "[device][cache]") {
  const auto& ctx = vr::test::device_context();
  TempDir dir;
  const std::string with_define = std::string("#define SHIFT 0.5f\n") + kProbeSource;
  const Program plain = Program::from_source(ctx, kProbeSource, "", dir.str());
  const Program defined = Program::from_source(ctx, with_define, "", dir.str());
  const Program optioned = Program::from_source(ctx, kProbeSource, "-DSHIFT=2.0f", dir.str());
  CHECK_FALSE(defined.from_cache());
  CHECK_FALSE(optioned.from_cache());
  CHECK(files_in(dir.path).size() == 3);

  // Each comes back from its own entry, with its own results.
  const Program defined2 = Program::from_source(ctx, with_define, "", dir.str());
  const Program optioned2 = Program::from_source(ctx, kProbeSource, "-DSHIFT=2.0f", dir.str());
  CHECK(defined2.from_cache());
  CHECK(optioned2.from_cache());
  check_probe(run_probe(ctx, defined2), 0.5f);
  check_probe(run_probe(ctx, optioned2), 2.0f);
  check_probe(run_probe(ctx, plain), 0.0f);
  CHECK(files_in(dir.path).size() == 3);
}

TEST_CASE("a corrupt or foreign cache entry falls back to a source build and is repaired",
          "[device][cache]") {
  const auto& ctx = vr::test::device_context();
  TempDir dir;
  const Program reference = Program::from_source(ctx, kProbeSource, "", dir.str());
  const auto want = run_probe(ctx, reference);
  const auto path = only_entry(dir);
  const auto good = read_bytes(path);
  const auto entry = vr::cl::read_cache_entry(path.string());
  REQUIRE(entry);

  const auto check_fallback_and_repair = [&](const char* what) {
    INFO(what);
    const Program rebuilt = Program::from_source(ctx, kProbeSource, "", dir.str());
    CHECK_FALSE(rebuilt.from_cache());
    CHECK(same_bits(run_probe(ctx, rebuilt), want));
    // The entry was overwritten with a good one, and is used again.
    const auto repaired = vr::cl::read_cache_entry(path.string());
    REQUIRE(repaired);
    CHECK(repaired->key == entry->key);
    CHECK(Program::from_source(ctx, kProbeSource, "", dir.str()).from_cache());
    CHECK(files_in(dir.path).size() == 1);
  };

  write_bytes(path, std::vector<unsigned char>(good.begin(), good.begin() + std::ptrdiff_t(good.size() / 2)));
  check_fallback_and_repair("truncated to half");
  write_bytes(path, {});
  check_fallback_and_repair("empty file");
  auto flipped = good;
  for (size_t at = 100; at < flipped.size(); at += flipped.size() / 7) flipped[at] ^= 0xff;
  write_bytes(path, flipped);
  check_fallback_and_repair("payload bytes flipped");

  // A well-formed entry for another key under this name (a copied file, or a hash collision).
  CacheEntry foreign = *entry;
  foreign.key[0] ^= 1;
  REQUIRE(vr::cl::write_cache_entry(path.string(), foreign));
  check_fallback_and_repair("entry of another key");
}

// Its own case: rusticl aborts the process on such a binary (tests/quirks.h).
TEST_CASE("a cache entry whose binary the driver refuses falls back to a source build and is repaired",
          "[device][cache]" VR_QUIRK_RUSTICL_BINARY_PANIC) {
  const auto& ctx = vr::test::device_context();
  TempDir dir;
  const Program reference = Program::from_source(ctx, kProbeSource, "", dir.str());
  const auto want = run_probe(ctx, reference);
  const auto path = only_entry(dir);
  const auto entry = vr::cl::read_cache_entry(path.string());
  REQUIRE(entry);
  // A well-formed entry (key and payload digest right) whose binary is another driver's, or garbage.
  CacheEntry refused = *entry;
  refused.binary.assign(4096, 0x5a);
  REQUIRE(vr::cl::write_cache_entry(path.string(), refused));
  const Program rebuilt = Program::from_source(ctx, kProbeSource, "", dir.str());
  CHECK_FALSE(rebuilt.from_cache());
  CHECK(same_bits(run_probe(ctx, rebuilt), want));
  const auto repaired = vr::cl::read_cache_entry(path.string());
  REQUIRE(repaired);
  CHECK(repaired->binary != refused.binary);
  CHECK(Program::from_source(ctx, kProbeSource, "", dir.str()).from_cache());
}

TEST_CASE("an unwritable cache directory still builds, from source each time", "[device][cache]") {
  const auto& ctx = vr::test::device_context();
  TempDir dir;
  write_bytes(dir.path / "plain", {1, 2, 3});
  const std::string below_file = (dir.path / "plain" / "cache").string();  // cannot be created, even by root
  for (int run = 0; run < 2; ++run) {
    const Program p = Program::from_source(ctx, kProbeSource, "", below_file);
    CHECK_FALSE(p.from_cache());
    check_probe(run_probe(ctx, p), 0.0f);
  }
  if (::geteuid() != 0) {  // root writes into read-only directories anyway
    const fs::path read_only = dir.path / "ro";
    fs::create_directory(read_only);
    ::chmod(read_only.c_str(), 0555);
    const Program p = Program::from_source(ctx, kProbeSource, "", read_only.string());
    CHECK_FALSE(p.from_cache());
    check_probe(run_probe(ctx, p), 0.0f);
    CHECK(files_in(read_only).empty());
  }
  CHECK(files_in(dir.path).size() == 1);  // only "plain"
}

TEST_CASE("VOLRENDER_CACHE_DIR=off writes nothing; otherwise programs use the environment's directory",
          "[device][cache]") {
  const auto& ctx = vr::test::device_context();
  TempDir home, xdg;
  ScopedEnv h("HOME", home.str());
  ScopedEnv x("XDG_CACHE_HOME", xdg.str());
  {
    ScopedEnv off("VOLRENDER_CACHE_DIR", std::string("off"));
    for (int run = 0; run < 2; ++run) {
      const Program p(ctx, vr::test::test_entry_files());
      CHECK_FALSE(p.from_cache());
    }
    CHECK(files_in(home.path).empty());
    CHECK(files_in(xdg.path).empty());
  }
  ScopedEnv unset("VOLRENDER_CACHE_DIR", std::nullopt);
  CHECK_FALSE(Program(ctx, vr::test::test_entry_files()).from_cache());
  CHECK(Program(ctx, vr::test::test_entry_files()).from_cache());
  CHECK(files_in(xdg.path / "volrender" / "kernels").size() == 1);
  CHECK(files_in(home.path).empty());
}

TEST_CASE("a program that fails to build from source throws BuildError and leaves no entry", "[device][cache]") {
  const auto& ctx = vr::test::device_context();
  TempDir dir;
  for (int run = 0; run < 2; ++run) {
    try {
      (void)Program::from_source(ctx, "this is not OpenCL C;\n", "", dir.str(), "broken.cl");
      FAIL("the build did not fail");
    } catch (const vr::cl::BuildError& e) {
      CHECK(std::string(e.what()).find("kernel build failed") != std::string::npos);
      CHECK(std::string(e.what()).find("broken.cl") != std::string::npos);
      CHECK(e.exit_code() == vr::kExitKernelBuild);
      CHECK(!e.log().empty());
    }
  }
  CHECK(files_in(dir.path).empty());
}
