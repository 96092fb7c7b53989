// The volume model: a regular grid of float32 densities placed in world space.
//
// Conventions (tested in tests/test_volume.cpp):
// - Voxel (i,j,k) is a sample point (not a cell) at origin + (i*sx, j*sy, k*sz); the volume's box
//   is [origin, origin + (n-1)*s], so the outermost samples lie on its faces.
// - Storage is x-fastest: index = i + nx*(j + ny*k).
// - World units: by default the box is scaled uniformly so that its longest side is 1, with its
//   minimum corner at the world origin (aspect ratio and anisotropic spacing kept), so that
//   dt = 0.005 gives about 200 samples across any volume. `--world physical` keeps the file's
//   own spacing and origin.
#pragma once
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace vr {

enum class WorldUnits { normalized, physical };

// Where a volume came from, as `volrender info` reports it.
struct VolumeSource {
  std::string name;              // file path or procedural spec
  std::string format;            // "bin", "nrrd", "procedural", ...
  std::string dtype = "float32"; // element type in the file
  glm::dvec3 file_spacing{1.0};  // spacing in the file's own units
  glm::dvec3 file_origin{0.0};   // origin in the file's own units
  double raw_min = 0, raw_max = 0;  // value range as stored
  std::string mapping = "as stored";  // how stored values became densities
};

// A named scalar field on the density's grid (--channel NAME=FILE, a .vdb's other float grids,
// Python's Volume(channels=...)): its stored values, never mapped, x-fastest like the density
// (docs/media.md). --classifier media reads its --emission channel from here.
struct Channel {
  std::string name;
  std::vector<float> values;
  VolumeSource source;  // where it came from; raw_min/raw_max: its range
};

struct Volume {
  glm::ivec3 dims{0};
  glm::vec3 spacing{1.0f};  // world units
  glm::vec3 origin{0.0f};   // world units
  std::vector<float> density;
  VolumeSource source;
  // Further channels on the same grid, in the order given; names are unique and never "density".
  std::vector<Channel> channels;
  // An RGB colour per voxel (a .vdb's `color` grid), x-fastest; empty without one. It tints the
  // scattering albedo of --classifier media.
  std::vector<glm::vec3> color;
  // A region of a larger grid (LoadOptions::region): the whole grid's dims and world origin and
  // where this region starts in it; spacing is the whole grid's.
  struct Whole {
    glm::ivec3 dims{0}, lo{0};
    glm::vec3 origin{0.0f};
  };
  std::optional<Whole> brick_of;

  size_t voxel_count() const { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z); }
  size_t index(int i, int j, int k) const { return size_t(i) + size_t(dims.x) * (size_t(j) + size_t(dims.y) * size_t(k)); }
  float at(int i, int j, int k) const { return density[index(i, j, k)]; }
  glm::vec3 position(int i, int j, int k) const { return origin + glm::vec3(i, j, k) * spacing; }
  glm::vec3 box_min() const { return origin; }
  glm::vec3 box_max() const { return origin + glm::vec3(dims - 1) * spacing; }
  glm::vec3 box_size() const { return glm::vec3(dims - 1) * spacing; }
  // The channel of that name, or nullptr.
  const Channel* find_channel(const std::string& name) const {
    for (const Channel& c : channels)
      if (c.name == name) return &c;
    return nullptr;
  }
  // The channels' names joined by ", " ("none" without any), for messages.
  std::string channel_names() const;
};

// Sets spacing and origin in world units from source.file_spacing/file_origin (see above).
void place_in_world(Volume& v, WorldUnits units);

// Limits applied before any allocation: a header that asks for more is rejected.
struct VolumeLimits {
  size_t max_voxels = size_t(1) << 30;  // 1 Gi voxels = 4 GiB of float32 densities
  int max_dim = 1 << 16;
};

// Throws InputError (naming `what`) for non-positive or absurd dims, or a voxel count beyond the
// limit; returns the voxel count. Computed without overflow.
size_t checked_voxel_count(const std::string& what, long long nx, long long ny, long long nz, const VolumeLimits& limits);

// Min and max over all densities (0,0 for an empty volume).
glm::vec2 value_range(const std::vector<float>& values);

}  // namespace vr
