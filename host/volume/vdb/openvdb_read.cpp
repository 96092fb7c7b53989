// .vdb input through OpenVDB: the whole file, one io::File per grid tree, each tree checked
// against the grid statistics stored with it; or a region read of the chosen grid, clipped. The
// layout check (layout.h) runs first, and anything OpenVDB still throws (std::exception and all
// openvdb::Exception types) becomes one InputError naming the file (guarded()).
#include <optional>

#include <openvdb/io/File.h>

#include "volume/formats.h"
#include "volume/vdb/grid.h"
#include "volume/vdb/layout.h"

namespace vr {
namespace vdb {
namespace {

// OpenVDB writes each grid's active box and voxel count into its metadata (grid statistics, on
// by default; the region read uses them): a whole read checks its tree against them.
void check_grid_statistics(const std::string& path, const openvdb::GridBase& g, const VdbGridInfo& tree) {
  const auto lo = g.getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MIN);
  const auto hi = g.getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MAX);
  const auto count = g.getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_VOXEL_COUNT);
  if (!lo || !hi || !count) return;  // written with grid statistics off
  const glm::ivec3 box[2] = {glm::ivec3(lo->value().x(), lo->value().y(), lo->value().z()),
                             glm::ivec3(hi->value().x(), hi->value().y(), hi->value().z())};
  check_tree_agrees(path, tree, uint64_t(std::max<int64_t>(count->value(), 0)), box, "the grid statistics stored with it");
}

}  // namespace

// Reads every grid's listing (trees included) and, when choose, also selects the grid to render.
// Each tree is read through an io::File of its own: OpenVDB checks its stream neither after a
// tree nor before the next grid, so a corrupted tree that reads past the end of the file would
// leave the stream failed under the next grid's header, whose transform name io::readString
// then sizes from a uint32 the failed read never wrote (whatever was on the stack: up to 4 GiB,
// allocated twice, for the string and for the KeyError message quoting it).
FileGrids read_vdb_file(const std::string& path, const LoadOptions& options, bool choose) {
  initialize_openvdb();
  check_vdb_layout(path, &openvdb::GridBase::isRegistered);
  return guarded(path, [&] {
    FileGrids out;
    std::vector<std::string> names;  // File::getGrids()'s order; "name[N]" for a repeated name
    {
      openvdb::io::File file(path);
      file.open(/*delayLoad=*/false);
      for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
      file.close();
    }
    openvdb::GridPtrVec grids;
    for (const std::string& name : names) {
      openvdb::io::File file(path);
      file.open(/*delayLoad=*/false);
      grids.push_back(file.readGrid(name));
      file.close();
    }
    for (const auto& g : grids) {
      out.listing.push_back(describe(*g));
      check_grid_statistics(path, *g, out.listing.back());
    }
    if (choose) {
      out.chosen_index = choose_grid(path, out.listing, options.grid);
      out.chosen = grids[out.chosen_index];
      for (const std::string& name : wanted_grids(options)) {
        const size_t i = find_grid(out.listing, name);
        out.wanted.push_back(i < grids.size() ? grids[i] : nullptr);
      }
    }
    return out;
  });
}

}  // namespace vdb

using namespace vdb;  // this folder's internals (grid.h, layout.h)

namespace {

// A region read of a .vdb: the grid is chosen from the grid metadata (names, types, classes and
// the active box and count OpenVDB writes with each grid, io::Archive's grid statistics), then
// only that grid is read, clipped to the region (File::readGrid with a world box: only the tree
// nodes meeting it are read, and clipped). Returns nothing where that metadata is missing (files
// written with grid statistics off): the caller reads the whole file then.
std::optional<StoredGrid> read_vdb_region(const std::string& path, const LoadOptions& options, uint64_t* active_read) {
  initialize_openvdb();
  check_vdb_layout(path, &openvdb::GridBase::isRegistered);  // the guard against OpenVDB's trust (top of file)
  openvdb::io::File file(path);
  file.open(/*delayLoad=*/false);
  const openvdb::GridPtrVecPtr metas = file.readAllGridMetadata();
  std::vector<VdbGridInfo> listing;
  for (const auto& m : *metas) {
    for (const auto& seen : listing)
      if (seen.name == m->getName()) return std::nullopt;  // duplicate names: readGrid(name) is ambiguous
    VdbGridInfo info;
    info.name = m->getName();
    info.type = m->valueType();
    info.grid_class = class_name(m->getGridClass());
    listing.push_back(info);
  }
  const openvdb::GridBase& meta = *(*metas)[choose_grid(path, listing, options.grid)];
  openvdb::CoordBBox box;
  if (options.index_box) {
    box = read_box(path, meta, options);
  } else {
    const auto lo = meta.getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MIN);
    const auto hi = meta.getMetadata<openvdb::Vec3IMetadata>(openvdb::GridBase::META_FILE_BBOX_MAX);
    const auto count = meta.getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_VOXEL_COUNT);
    if (!lo || !hi || !count) return std::nullopt;
    box = openvdb::CoordBBox(openvdb::Coord(lo->value()), openvdb::Coord(hi->value()));
    if (count->value() <= 0 || box.empty())
      throw InputError(path + ": grid '" + meta.getName() + "' has no active voxels (nothing to render; --vdb-box gives a box to read)");
  }
  StoredGrid out = dense_grid(path, meta, box, options, "vdb", [&](const openvdb::CoordBBox& fill) {
    // The fill box's voxel centres, widened by one voxel: readGrid rounds the world box to
    // voxels (Transform::worldToIndexNodeCentered), so the index box it clips to holds `fill`;
    // whatever lies outside `fill` is not copied.
    const openvdb::math::Transform& t = meta.transform();
    const openvdb::BBoxd world(t.indexToWorld(fill.min().asVec3d() - openvdb::Vec3d(1.0)),
                               t.indexToWorld(fill.max().asVec3d() + openvdb::Vec3d(1.0)));
    return file.readGrid(meta.getName(), world);
  }, active_read);
  file.close();
  return out;
}

// Channels and colour (`extras`) come with whole reads only (load_stored_grid refuses channels
// with a region).
StoredGrid read_vdb_any(const std::string& path, const LoadOptions& options, uint64_t* active_read, StoredExtras* extras) {
  return guarded(path, [&] {
    if (options.region)
      if (auto part = read_vdb_region(path, options, active_read)) return std::move(*part);
    const FileGrids files = read_vdb_file(path, options, true);
    StoredGrid out = dense_whole(path, files.chosen, options, "vdb", active_read);
    if (extras) resample_extras(path, files, read_box(path, *files.chosen, options), options, *extras);
    return out;
  });
}

}  // namespace

namespace formats {

StoredGrid read_vdb(const std::string& path, const LoadOptions& options, StoredExtras* extras) {
  return read_vdb_any(path, options, nullptr, extras);
}

}  // namespace formats

uint64_t vdb_active_voxels_read(const std::string& path, const LoadOptions& options) {
  uint64_t n = 0;
  read_vdb_any(path, options, &n, nullptr);
  return n;
}

}  // namespace vr
