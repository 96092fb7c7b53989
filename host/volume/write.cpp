// NRRD and `.bin` encoders; zlib for gzip, util/file.h's write_file_atomically for the files.
#include "volume/write.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <zlib.h>

#include "util/error.h"
#include "util/file.h"

namespace vr {
namespace {

// %.17g round-trips every double exactly.
std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

const char* nrrd_type_name(DType t) {
  switch (t) {
    case DType::float32: return "float";
    case DType::float64: return "double";
    default: return dtype_name(t);
  }
}

std::string gzip_bytes(const std::string& path, const std::string& data) {
  z_stream zs{};
  if (deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16 /* gzip wrapper */, 8, Z_DEFAULT_STRATEGY) != Z_OK)
    throw InputError(path + ": cannot initialise zlib");
  std::string out;
  std::vector<unsigned char> chunk(1 << 16);
  size_t consumed = 0;
  int ret = Z_OK;
  do {
    const size_t piece = std::min<size_t>(data.size() - consumed, size_t(1) << 30);
    zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + consumed));
    zs.avail_in = uInt(piece);
    const bool last = consumed + piece == data.size();
    do {
      zs.next_out = chunk.data();
      zs.avail_out = uInt(chunk.size());
      ret = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
      out.append(reinterpret_cast<const char*>(chunk.data()), chunk.size() - zs.avail_out);
    } while (zs.avail_out == 0);
    consumed += piece - zs.avail_in;
  } while (ret != Z_STREAM_END && ret != Z_STREAM_ERROR);
  deflateEnd(&zs);
  if (ret != Z_STREAM_END) throw InputError(path + ": gzip compression failed");
  return out;
}

std::string filename_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

}  // namespace

void write_nrrd(const std::string& path, const StoredGrid& grid, bool gzip, const NrrdKeyValues& key_values) {
  for (const auto& [key, value] : key_values)
    if (key.empty() || key.find(":=") != std::string::npos || (key + value).find_first_of("\r\n") != std::string::npos)
      throw InputError(path + ": NRRD key/value '" + key + "' cannot be written (empty key, ':=' in the key, or a line break)");
  const size_t expected = grid.voxel_count() * dtype_size(grid.dtype);
  if (grid.bytes.size() != expected) throw InputError(path + ": internal error: grid holds no data");
  std::string data(reinterpret_cast<const char*>(grid.bytes.data()), grid.bytes.size());
  if (!host_is_little_endian())
    swap_bytes(reinterpret_cast<unsigned char*>(&data[0]), grid.voxel_count(), dtype_size(grid.dtype));
  if (gzip) data = gzip_bytes(path, data);

  const glm::dvec3 s = grid.spacing, o = grid.origin;
  std::string header = "NRRD0004\n# written by volrender " VOLRENDER_VERSION "\n";
  header += std::string("type: ") + nrrd_type_name(grid.dtype) + "\n";
  header += "dimension: 3\nspace dimension: 3\n";
  header += "sizes: " + std::to_string(grid.dims.x) + " " + std::to_string(grid.dims.y) + " " + std::to_string(grid.dims.z) + "\n";
  header += "space directions: (" + exact(s.x) + ",0,0) (0," + exact(s.y) + ",0) (0,0," + exact(s.z) + ")\n";
  header += "space origin: (" + exact(o.x) + "," + exact(o.y) + "," + exact(o.z) + ")\n";
  header += "endian: little\n";
  header += std::string("encoding: ") + (gzip ? "gzip" : "raw") + "\n";
  for (const auto& [key, value] : key_values) header += key + ":=" + value + "\n";
  const bool detached = path.size() > 5 && path.compare(path.size() - 5, 5, ".nhdr") == 0;
  if (detached) {
    const std::string data_path = path.substr(0, path.size() - 5) + (gzip ? ".raw.gz" : ".raw");
    header += "data file: " + filename_of(data_path) + "\n";
    write_file_atomically(data_path, data);  // the data first: the header never names a missing file
    write_file_atomically(path, header);
  } else {
    write_file_atomically(path, header + "\n" + data);
  }
}

void write_bin(const std::string& path, const Volume& volume) {
  const glm::dvec3 s = volume.source.file_spacing;
  const double tol = 1e-6 * std::max({s.x, s.y, s.z});
  if (std::fabs(s.x - s.y) > tol || std::fabs(s.x - s.z) > tol)
    throw InputError(path + ": the .bin layout has one spacing for all axes, this volume's spacing is " + exact(s.x) + " " +
                     exact(s.y) + " " + exact(s.z) + " (anisotropic): write NRRD instead");
  if (glm::any(glm::lessThan(volume.dims, glm::ivec3(2))))
    throw InputError(path + ": the .bin layout needs at least 2 samples on every axis (its spacing is Lx/(nx-1))");
  std::string bytes(24 + 4 * volume.density.size(), '\0');
  auto put32 = [&](size_t at, uint32_t u) {
    for (int b = 0; b < 4; ++b) bytes[at + size_t(b)] = char((u >> (8 * b)) & 0xFF);  // little-endian
  };
  auto put_f32 = [&](size_t at, float f) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    put32(at, u);
  };
  for (int a = 0; a < 3; ++a) {
    put32(size_t(4 * a), uint32_t(volume.dims[a]));
    put_f32(size_t(12 + 4 * a), float(double(volume.dims[a] - 1) * s.x));  // L = (n-1) * spacing
  }
  for (size_t i = 0; i < volume.density.size(); ++i) put_f32(24 + 4 * i, volume.density[i]);
  write_file_atomically(path, bytes);
}

}  // namespace vr
