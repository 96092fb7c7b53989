// The one harness behind every volume-file fuzz target (tests/fuzz/fuzz_*.cpp) and the Catch2
// replay of tests/fuzz/regressions/ (tests/test_failures.cpp): the input becomes a file with the
// target's extension in a private scratch folder and goes through vr::load_volume_file() with a
// small voxel limit. vr::Error is the expected outcome of a bad file; anything else (another
// exception, a sanitizer report, a broken invariant of the loaded volume) is a bug and crashes.
//
// Input layout, the same for every target:
//   HEADER [ "\n#-fuzz-data-#\n" PAYLOAD ]
// HEADER is written to input.<ext>; PAYLOAD (empty without the marker) to data.raw next to it, so
// detached headers (.nhdr "data file: data.raw", .mhd "ElementDataFile = data.raw") reach their
// data. The raw target first takes 4 bytes of options (see raw_options()).
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <unistd.h>

#include "util/error.h"
#include "volume/load.h"

namespace vr::fuzz {

inline constexpr char kDataMarker[] = "\n#-fuzz-data-#\n";
inline constexpr size_t kMaxVoxels = size_t(1) << 20;  // 4 MiB of float32: far below -malloc_limit_mb

// A private folder for one process's input files; removed with its files on destruction.
class Scratch {
 public:
  Scratch() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/vr_fuzz_XXXXXX";
    if (!::mkdtemp(pattern.data())) {
      std::perror("vr::fuzz: mkdtemp");
      std::abort();
    }
    dir_ = pattern;
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  ~Scratch() {
    for (const auto& f : written_) std::remove(f.c_str());
    ::rmdir(dir_.c_str());
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  void write(const std::string& name, const uint8_t* data, size_t size) {
    const std::string p = path(name);
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    out.close();
    if (!out) {
      std::fprintf(stderr, "vr::fuzz: cannot write %s\n", p.c_str());
      std::abort();
    }
    for (const auto& f : written_)
      if (f == p) return;
    written_.push_back(p);
  }

 private:
  std::string dir_;
  std::vector<std::string> written_;
};

// The raw target's options from its first 4 bytes (the rest is the file):
//   byte 0: bits 0-2 dtype, bit 3 big-endian, bits 4-5 header bytes {0,1,7,64},
//           bits 6-7 spacing {not given, 0.5,1,2, 0,-1,NaN, 1e-30,1,3e38}
//   byte 1, byte 2: nx, ny (0 allowed: rejected)
//   byte 3: nz; 0 = as many slices as the file holds, 255 = -1 (rejected)
inline LoadOptions raw_options(const uint8_t* d, size_t file_size) {
  static const char* const kTypes[8] = {"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"};
  static const size_t kSizes[8] = {1, 1, 2, 2, 4, 4, 4, 8};
  static const long long kHeader[4] = {0, 1, 7, 64};
  static const double kSpacing[4][3] = {{1, 1, 1}, {0.5, 1, 2}, {0, -1, NAN}, {1e-30, 1, 3e38}};
  LoadOptions o;
  o.limits.max_voxels = kMaxVoxels;
  const int type = d[0] & 7;
  o.raw.dtype = kTypes[type];
  o.raw.endian = (d[0] & 8) ? "big" : "little";
  o.raw.header_bytes = kHeader[(d[0] >> 4) & 3];
  const int sp = (d[0] >> 6) & 3;
  if (sp) o.raw.spacing = std::array<double, 3>{kSpacing[sp][0], kSpacing[sp][1], kSpacing[sp][2]};
  const long long nx = d[1], ny = d[2];
  long long nz = d[3] == 255 ? -1 : d[3];
  if (nz == 0) {
    const long long payload = (long long)file_size - o.raw.header_bytes;
    const long long slice = nx * ny * (long long)kSizes[type];
    nz = slice > 0 && payload > 0 ? payload / slice : 1;
    if (nz < 1) nz = 1;
  }
  o.raw.dims = std::array<long long, 3>{nx, ny, nz};
  return o;
}

// A loaded volume that breaks an invariant: not a vr::Error, so it escapes the harness and
// crashes the fuzzer (std::terminate), and fails the Catch2 replay with its message.
struct InvariantViolation : std::logic_error {
  using std::logic_error::logic_error;
};

// What every successfully loaded volume must satisfy, whatever the file said.
inline void check_invariants(const Volume& v, const std::string& what) {
  auto fail = [&](const char* why) {
    throw InvariantViolation(what + ": loaded volume breaks an invariant: " + why);
  };
  if (v.dims.x < 1 || v.dims.y < 1 || v.dims.z < 1) fail("a dimension below 1");
  if (v.voxel_count() > kMaxVoxels) fail("more voxels than LoadOptions::limits.max_voxels");
  if (v.density.size() != v.voxel_count()) fail("density count differs from dims");
  for (float x : v.density)
    if (!std::isfinite(x)) fail("a NaN or Inf density");
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(v.spacing[a]) || v.spacing[a] < 0) fail("world spacing not finite and non-negative");
    if (!std::isfinite(v.origin[a])) fail("world origin not finite");
  }
}

// Runs one input through the loader for extension `ext` ("bin", "nrrd", ...; "raw" decodes the
// options prefix). Returns 0 (libFuzzer's "keep going"); a bug throws past it or aborts.
inline int fuzz_volume(Scratch& scratch, const std::string& ext, const uint8_t* data, size_t size) {
  LoadOptions options;
  options.limits.max_voxels = kMaxVoxels;
  if (ext == "raw") {
    if (size < 4) return 0;
    options = raw_options(data, size - 4);
    data += 4;
    size -= 4;
  }
  size_t header = size;
  const size_t mlen = sizeof(kDataMarker) - 1;
  for (size_t i = 0; i + mlen <= size; ++i)
    if (std::memcmp(data + i, kDataMarker, mlen) == 0) {
      header = i;
      break;
    }
  scratch.write("input." + ext, data, header);
  const size_t payload = header < size ? header + mlen : size;
  scratch.write("data.raw", data + payload, size - payload);
  const std::string path = scratch.path("input." + ext);
  // VR_FUZZ_VERBOSE=1 prints each outcome: handy when replaying one file by hand.
  static const bool verbose = std::getenv("VR_FUZZ_VERBOSE") != nullptr;
  // Twice: as the CLI loads by default, then in the file's own units (spacing and origin as
  // stored) with NaN/Inf replaced, the other mapping paths.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      options.world = WorldUnits::physical;
      options.nan_as = 0.0f;
    }
    const std::string what = path + (pass ? " (--world physical --nan-as 0)" : "");
    try {
      const Volume v = load_volume_file(path, options);
      check_invariants(v, what);
      if (verbose) std::fprintf(stderr, "vr::fuzz: %s: loaded %dx%dx%d %s\n", what.c_str(), v.dims.x, v.dims.y, v.dims.z, v.source.format.c_str());
    } catch (const vr::Error& e) {
      // A clean rejection: what malformed input should get.
      if (verbose) std::fprintf(stderr, "vr::fuzz: %s: rejected (exit %d): %s\n", what.c_str(), e.exit_code(), e.what());
    }
  }
  return 0;
}

}  // namespace vr::fuzz
