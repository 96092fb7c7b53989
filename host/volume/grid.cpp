// Element types, byte order and the value range of stored grids.
#include "volume/grid.h"

#include <algorithm>
#include <string>
#include <utility>

#include "util/error.h"

namespace vr {

void check_region(const std::string& what, const VoxelBox& box, glm::ivec3 dims) {
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] >= dims[a] || box.lo[a] > box.hi[a])
      throw InputError(what + ": region " + std::to_string(box.lo.x) + "," + std::to_string(box.lo.y) + "," +
                       std::to_string(box.lo.z) + " .. " + std::to_string(box.hi.x) + "," + std::to_string(box.hi.y) +
                       "," + std::to_string(box.hi.z) + " is not inside the grid");
}

StoredGrid crop(const StoredGrid& grid, const VoxelBox& box) {
  check_region(grid.name, box, grid.dims);
  StoredGrid out;
  out.name = grid.name;
  out.format = grid.format;
  out.dtype = grid.dtype;
  out.spacing = grid.spacing;
  out.origin = grid.origin;
  out.values_are_densities = grid.values_are_densities;
  out.dims = box.dims();
  out.region = box;
  out.whole_dims = grid.dims;
  const size_t e = dtype_size(grid.dtype), row = size_t(out.dims.x) * e;
  out.bytes.resize(out.voxel_count() * e);
  unsigned char* dst = out.bytes.data();
  for (int k = box.lo.z; k <= box.hi.z; ++k)
    for (int j = box.lo.y; j <= box.hi.y; ++j, dst += row) {
      const size_t at = size_t(box.lo.x) + size_t(grid.dims.x) * (size_t(j) + size_t(grid.dims.y) * size_t(k));
      std::memcpy(dst, grid.bytes.data() + at * e, row);
    }
  return out;
}

const char* dtype_name(DType t) {
  switch (t) {
    case DType::uint8: return "uint8";
    case DType::int8: return "int8";
    case DType::uint16: return "uint16";
    case DType::int16: return "int16";
    case DType::uint32: return "uint32";
    case DType::int32: return "int32";
    case DType::float32: return "float32";
    case DType::float64: break;
  }
  return "float64";
}

size_t dtype_size(DType t) {
  return visit_dtype(t, [](auto tag) { return sizeof(tag); });
}

bool dtype_is_float(DType t) { return t == DType::float32 || t == DType::float64; }

std::optional<DType> parse_dtype(const std::string& name) {
  for (DType t : {DType::uint8, DType::int8, DType::uint16, DType::int16, DType::uint32, DType::int32, DType::float32,
                  DType::float64})
    if (name == dtype_name(t)) return t;
  return std::nullopt;
}

bool host_is_little_endian() {
  const uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

void swap_bytes(unsigned char* data, size_t count, size_t element_size) {
  if (element_size < 2) return;
  for (size_t i = 0; i < count; ++i) std::reverse(data + i * element_size, data + (i + 1) * element_size);
}

std::pair<double, double> stored_range(const StoredGrid& grid) {
  const size_t n = grid.voxel_count();
  if (n == 0 || grid.bytes.size() < n * dtype_size(grid.dtype)) return {0.0, 0.0};
  return visit_dtype(grid.dtype, [&](auto tag) {
    using T = decltype(tag);
    T lo = grid.get<T>(0), hi = lo;
    for (size_t i = 1; i < n; ++i) {
      const T v = grid.get<T>(i);
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    return std::pair<double, double>(double(lo), double(hi));
  });
}

}  // namespace vr
