// What vdb.h offers besides the readers: the grid listing of `volrender info` and a grid's extent
// for a sequence's union box, from either format.
#include "volume/vdb.h"

#include "util/path.h"
#include "volume/vdb/grid.h"

namespace vr {
using namespace vdb;  // this folder's internals (grid.h, layout.h)

namespace {

FileGrids read_any(const std::string& path, const LoadOptions& options, bool choose) {
  return lower_extension(path) == "nvdb" ? read_nvdb_file(path, options, choose) : read_vdb_file(path, options, choose);
}

}  // namespace

bool is_vdb_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == "vdb" || ext == "nvdb";
}

VdbListing list_vdb_grids(const std::string& path, const LoadOptions& options) {
  VdbListing out;
  out.format = lower_extension(path) == "nvdb" ? "nvdb" : "vdb";
  FileGrids files = read_any(path, options, false);
  out.grids = files.listing;
  try {
    out.chosen = out.grids[choose_grid(path, out.grids, options.grid)].name;
  } catch (const InputError& e) {
    const std::string message = e.what();
    out.not_chosen = message.rfind(path + ": ", 0) == 0 ? message.substr(path.size() + 2) : message;
  }
  return out;
}

VdbExtent vdb_extent(const std::string& path, const LoadOptions& options) {
  const FileGrids files = read_any(path, options, true);
  VdbExtent e;
  axis_aligned_map(path, *files.chosen, e.voxel_size, e.translation);
  const VdbGridInfo& g = files.listing[files.chosen_index];
  e.empty = g.empty;
  e.box_min = g.box_min;
  e.box_max = g.box_max;
  return e;
}

}  // namespace vr
