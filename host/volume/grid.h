// A volume as its file stores it: element type, dims, spacing, origin and the values themselves,
// before any mapping to densities. The loaders produce it, `convert` writes it back out, and
// volume_from_grid() turns it into the float densities the renderer uses.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace vr {

enum class DType { uint8, int8, uint16, int16, uint32, int32, float32, float64 };

const char* dtype_name(DType t);  // "uint8", ... "float64"
size_t dtype_size(DType t);
bool dtype_is_float(DType t);
// Parses the names above; nullopt for anything else.
std::optional<DType> parse_dtype(const std::string& name);

// Calls f(T{}) with the C++ type that stores elements of type t.
template <class F>
decltype(auto) visit_dtype(DType t, F&& f) {
  switch (t) {
    case DType::uint8: return f(uint8_t{});
    case DType::int8: return f(int8_t{});
    case DType::uint16: return f(uint16_t{});
    case DType::int16: return f(int16_t{});
    case DType::uint32: return f(uint32_t{});
    case DType::int32: return f(int32_t{});
    case DType::float32: return f(float{});
    case DType::float64: break;
  }
  return f(double{});
}

// A box of voxel indices, lo..hi inclusive on every axis.
struct VoxelBox {
  glm::ivec3 lo{0}, hi{-1};
  glm::ivec3 dims() const { return hi - lo + 1; }
  bool operator==(const VoxelBox& o) const { return lo == o.lo && hi == o.hi; }
};

// Chooses the part of a grid to read once its header gives the whole grid's dims and spacing
// (the file's units): region reads (LoadOptions::region, volrender-mpi --distribute bricks).
using RegionChooser = std::function<VoxelBox(glm::ivec3 dims, glm::dvec3 spacing)>;

struct StoredGrid {
  std::string name;    // the path the user gave
  std::string format;  // "bin", "raw", "nrrd", "metaimage", "vtk"
  DType dtype = DType::float32;
  glm::ivec3 dims{0};
  glm::dvec3 spacing{1.0};  // the file's own units
  glm::dvec3 origin{0.0};
  // The report's .bin stores densities the report's classifier is defined on: keep them as
  // they are. Every other format is mapped to [0,1] by its min and max.
  bool values_are_densities = false;
  // voxel_count() elements of dtype, x fastest, in the host's byte order.
  std::vector<unsigned char> bytes;
  // Set when only a region of the file was read: dims and bytes are the region's, whole_dims the
  // file's grid, region the box read (spacing and origin stay the whole grid's).
  std::optional<VoxelBox> region;
  glm::ivec3 whole_dims{0};

  size_t voxel_count() const { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z); }
  // Element i as T (T must be the type of dtype); memcpy keeps it free of aliasing issues.
  template <class T>
  T get(size_t i) const {
    T v;
    std::memcpy(&v, bytes.data() + i * sizeof(T), sizeof(T));
    return v;
  }
  template <class T>
  void set(size_t i, T v) {
    std::memcpy(bytes.data() + i * sizeof(T), &v, sizeof(T));
  }
  double value(size_t i) const {
    return visit_dtype(dtype, [&](auto tag) { return double(get<decltype(tag)>(i)); });
  }
};

// True when this machine stores multi-byte numbers little-endian.
bool host_is_little_endian();

// Reverses the byte order of each element_size-byte element in place.
void swap_bytes(unsigned char* data, size_t count, size_t element_size);

// The region `box` of `grid` (a whole grid), with region and whole_dims set.
StoredGrid crop(const StoredGrid& grid, const VoxelBox& box);

// Throws InputError unless `box` is a non-empty box inside `dims` (naming `what`).
void check_region(const std::string& what, const VoxelBox& box, glm::ivec3 dims);

// Min and max of the stored values ({0,0} for an empty grid).
std::pair<double, double> stored_range(const StoredGrid& grid);

}  // namespace vr
