// OpenVDB (.vdb) and NanoVDB (.nvdb) files: the grid listing of `volrender info`, the extent of
// a sequence's frames, and the `.vdb` writer of `convert`. The readers behind load_stored_grid()
// are formats::read_vdb / read_nvdb (formats.h). OpenVDB's and NanoVDB's headers are included in
// host/volume/vdb/ only (the formats' readers, the layout checks, the shared grid code with the listing, the writer):
// they are heavy, and keeping them out of every other translation unit keeps the build of the
// rest fast.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "volume/load.h"
#include "volume/volume.h"

namespace vr {

// One grid of a VDB file as `volrender info` lists it.
struct VdbGridInfo {
  std::string name;
  std::string type;        // "float", "double", "vec3s", "int32", ... (OpenVDB's value type names)
  std::string grid_class;  // "fog volume", "level set", "staggered", "unknown"
  bool saved_as_half = false;
  uint64_t active_voxels = 0;
  bool empty = true;            // no active voxels: no bounding box
  bool box_known = true;        // false: a NanoVDB grid of a type volrender does not read
  glm::ivec3 box_min{0}, box_max{0};  // active bounding box, index coordinates, inclusive
  glm::dvec3 voxel_size{1.0};
  std::string transform;        // the map type, e.g. "ScaleTranslateMap"
};

struct VdbListing {
  std::string format;  // "vdb" or "nvdb"
  std::vector<VdbGridInfo> grids;
  std::string chosen;     // the grid `render` would use with these options, empty if none
  std::string not_chosen; // why none can be rendered, when chosen is empty
};

// True for the extensions .vdb and .nvdb.
bool is_vdb_path(const std::string& path);

// Every grid of a .vdb/.nvdb file, read in full (exact active counts and boxes), and which one
// the options (options.grid) select. Throws InputError for a malformed file.
VdbListing list_vdb_grids(const std::string& path, const LoadOptions& options);

// The selected grid's active bounding box and placement, for a sequence's union box: reads and
// checks the grid like load_stored_grid() does, without building the dense copy.
struct VdbExtent {
  bool empty = true;
  glm::ivec3 box_min{0}, box_max{0};
  glm::dvec3 voxel_size{1.0};
  glm::dvec3 translation{0.0};  // world position of index (0,0,0)
};
VdbExtent vdb_extent(const std::string& path, const LoadOptions& options);

// Testing hook: the active voxel count of the grid a load_stored_grid() of this .vdb with these
// options reads before its dense copy (a region read reads the chosen grid clipped to the region).
uint64_t vdb_active_voxels_read(const std::string& path, const LoadOptions& options);

// Writes `volume`'s densities as a float grid named "density" (fog volume, background 0) whose
// voxel (i,j,k) is the volume's voxel (i,j,k), with voxel size = the file spacing and
// translation = the file origin, and each channel likewise as a float grid of its name. A voxel
// is active where |value| > tolerance; the others are left at the background. Blosc compression
// where OpenVDB has it, else zip. Atomic.
void write_vdb(const std::string& path, const Volume& volume, double tolerance);

}  // namespace vr
