// Element types, byte order and the value range of stored grids.
#include "volume/grid.h"

#include <algorithm>
#include <utility>

namespace vr {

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
