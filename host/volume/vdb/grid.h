// One grid, whatever the file (.vdb read by OpenVDB, .nvdb converted from NanoVDB): the listing,
// the choice of the grid to render, its placement and its dense copy; and the two formats'
// readers (openvdb_read.cpp, nanovdb_read.cpp) that produce the grids. Included by
// host/volume/vdb/ only, the one folder that sees OpenVDB's headers (see vdb.h).
#pragma once
#include <cstdint>
#include <exception>
#include <functional>
#include <new>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <openvdb/openvdb.h>

#include "util/error.h"
#include "volume/header_io.h"
#include "volume/load.h"
#include "volume/vdb.h"

namespace vr::vdb {

void initialize_openvdb();

std::string class_name(openvdb::GridClass c);

// The listing of one OpenVDB grid, fully read (exact active count and box).
VdbGridInfo describe(const openvdb::GridBase& g);

// Which grid to render: options.grid, else "density", else the only scalar grid. Returns its
// index, or throws InputError with the reason, naming the file.
size_t choose_grid(const std::string& path, const std::vector<VdbGridInfo>& grids, const std::string& requested);

// The grid's index -> world map as per-axis spacing and a translation, or InputError naming
// what it is instead.
void axis_aligned_map(const std::string& path, const openvdb::GridBase& g, glm::dvec3& spacing, glm::dvec3& translation);

// The grids besides the chosen one that the options ask for: LoadOptions::channels without a
// file, in order, then "color" with read_color (docs/media.md).
std::vector<std::string> wanted_grids(const LoadOptions& options);

// The grids of a file: OpenVDB reads .vdb itself; .nvdb grids are converted. The listing covers
// all; `chosen` is the grid to render, `wanted` those wanted_grids() names (null where the file
// has no grid of that name).
struct FileGrids {
  std::vector<VdbGridInfo> listing;
  openvdb::GridBase::Ptr chosen;
  size_t chosen_index = 0;
  std::vector<openvdb::GridBase::Ptr> wanted;
};

// The index of the grid named `name` in the listing, or listing.size().
size_t find_grid(const std::vector<VdbGridInfo>& listing, const std::string& name);

// The error for a grid that cannot be a channel (not float or double).
InputError channel_type_error(const std::string& path, const std::string& name, const std::string& type);

// The channels and colour `files.wanted` holds (wanted_grids(options)'s order), each sampled at
// the world position of every voxel of `box` in `files.chosen`'s index space: trilinear in its
// own index space at its own transform, its inactive voxels (and all outside its tree) reading as
// its background. A channel the file lacks: InputError naming the file's grids.
void resample_extras(const std::string& path, const FileGrids& files, const openvdb::CoordBBox& box, const LoadOptions& options,
                     StoredExtras& out);

template <class F>
auto guarded(const std::string& path, F&& f) {
  try {
    return f();
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw InputError(path + ": out of memory while reading the file (corrupted sizes?)");
  } catch (const openvdb::Exception& e) {
    throw InputError(path + ": " + io::excerpt(e.what()));
  } catch (const std::exception& e) {
    throw InputError(path + ": " + io::excerpt(e.what()));
  }
}

// A grid's tree, read in full (`tree`), against what the file says of it apart from the tree
// (`stored`): its active voxel count and, where `stored_box`, its active box (see grid.cpp).
void check_tree_agrees(const std::string& path, const VdbGridInfo& tree, uint64_t stored_count, const glm::ivec3* stored_box,
                       const char* stored_what);

// The box to read: options.index_box if given, else the grid's active bounding box.
openvdb::CoordBBox read_box(const std::string& path, const openvdb::GridBase& g, const LoadOptions& options);

// The dense copy of a grid. `placement` gives the name and transform; `box` the index box to
// copy (read_box()); `values(fill)` returns the grid whose values fill `fill` (the region's part
// of the box, or the whole box): `placement` itself after a whole read, a clipped read otherwise.
// `active_read`, when given, receives the active voxel count of that grid (testing hook).
using ReadValues = std::function<openvdb::GridBase::Ptr(const openvdb::CoordBBox& fill)>;
StoredGrid dense_grid(const std::string& path, const openvdb::GridBase& placement, const openvdb::CoordBBox& box,
                      const LoadOptions& options, const char* format, const ReadValues& values, uint64_t* active_read);
// The dense copy of a grid read whole.
StoredGrid dense_whole(const std::string& path, const openvdb::GridBase::Ptr& g, const LoadOptions& options, const char* format,
                       uint64_t* active_read = nullptr);

// Every grid's listing of a file (trees included) and, when `choose`, the grid to render and the
// wanted ones, read whole: a .vdb (openvdb_read.cpp) or a .nvdb converted to an OpenVDB grid
// (nanovdb_read.cpp).
FileGrids read_vdb_file(const std::string& path, const LoadOptions& options, bool choose);
FileGrids read_nvdb_file(const std::string& path, const LoadOptions& options, bool choose);

}  // namespace vr::vdb
