// Format dispatch and the report's `.bin` loader.
#include "volume/load.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "util/error.h"

namespace vr {
namespace {

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// Little-endian decode, independent of the host's byte order.
int32_t le_i32(const unsigned char* p) { return int32_t(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24); }
float le_f32(const unsigned char* p) {
  const uint32_t u = uint32_t(le_i32(p));
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

}  // namespace

void check_finite(std::vector<float>& values, const std::string& what, const LoadOptions& options) {
  size_t bad = 0;
  for (float& v : values)
    if (!std::isfinite(v)) {
      ++bad;
      if (options.nan_as) v = *options.nan_as;
    }
  if (bad && !options.nan_as)
    throw InputError(what + ": " + std::to_string(bad) + " NaN or Inf values (use --nan-as V to replace them)");
}

Volume load_bin(const std::string& path, const LoadOptions& options) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path + ": cannot open file");
  const long long file_size = static_cast<long long>(in.tellg());
  in.seekg(0);
  constexpr long long kHeader = 24;
  unsigned char header[kHeader];
  if (file_size < kHeader || !in.read(reinterpret_cast<char*>(header), kHeader))
    throw InputError(path + ": truncated .bin header (" + std::to_string(file_size) + " bytes, need 24)");
  const long long nx = le_i32(header), ny = le_i32(header + 4), nz = le_i32(header + 8);
  const double L[3] = {le_f32(header + 12), le_f32(header + 16), le_f32(header + 20)};
  const size_t count = checked_voxel_count(path, nx, ny, nz, options.limits);
  for (double l : L)
    if (!(l > 0) || !std::isfinite(l)) throw InputError(path + ": physical size must be positive and finite");
  if (nx < 2) throw InputError(path + ": nx must be at least 2 (spacing is Lx/(nx-1))");
  const long long expected = kHeader + 4 * static_cast<long long>(count);
  if (file_size != expected)
    throw InputError(path + ": payload size mismatch: header says " + std::to_string(nx) + "x" + std::to_string(ny) +
                     "x" + std::to_string(nz) + " float32 (" + std::to_string(expected) + " bytes), file has " +
                     std::to_string(file_size) + (file_size < expected ? " (truncated)" : " (oversized)"));
  std::vector<unsigned char> bytes(count * 4);
  if (!in.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(bytes.size())))
    throw InputError(path + ": read error");

  Volume v;
  v.dims = glm::ivec3(int(nx), int(ny), int(nz));
  v.density.resize(count);
  for (size_t i = 0; i < count; ++i) v.density[i] = le_f32(bytes.data() + 4 * i);
  check_finite(v.density, path, options);
  v.source.name = path;
  v.source.format = "bin";
  v.source.file_spacing = glm::dvec3(L[0] / double(nx - 1));
  const glm::vec2 r = value_range(v.density);
  v.source.raw_min = r.x;
  v.source.raw_max = r.y;
  v.source.mapping = "as stored";
  return v;
}

Volume load_volume_file(const std::string& path, const LoadOptions& options) {
  const std::string ext = extension(path);
  Volume v;
  if (ext == "bin") {
    v = load_bin(path, options);
  } else {
    throw InputError(path + ": unknown volume format '." + ext + "' (supported: .bin)");
  }
  if (options.range) {
    const double lo = (*options.range)[0], hi = (*options.range)[1];
    if (!(hi > lo)) throw InputError("--range: HI must be greater than LO");
    for (float& d : v.density) d = float(std::clamp((double(d) - lo) / (hi - lo), 0.0, 1.0));
    v.source.mapping = "window [" + std::to_string(lo) + ", " + std::to_string(hi) + "] -> [0,1], clamped";
  }
  place_in_world(v, options.world);
  return v;
}

}  // namespace vr
