// .nvdb input through NanoVDB: the file read whole and its layout checked (layout.h), each float
// or double grid's node tables and checksum checked, then nanoToOpenVDB() turns the chosen grid
// into an OpenVDB grid, checked against the tree header's voxel count and the root's box; from
// there both formats share one path (grid.h).
#include <cstring>
#include <sstream>

#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/NanoToOpenVDB.h>

#include "volume/formats.h"
#include "volume/vdb/grid.h"
#include "volume/vdb/layout.h"

namespace vr {
namespace vdb {
namespace {

std::string read_whole_file(const std::string& path) {
  long long size = 0;
  std::ifstream in = io::open_input(path, path, size);
  std::string bytes(size_t(size), '\0');
  if (size > 0 && !in.read(&bytes[0], std::streamsize(size))) throw InputError(path + ": read error");
  return bytes;
}

std::string nano_type_name(nanovdb::GridType t) {
  switch (t) {
    case nanovdb::GridType::Float: return "float";
    case nanovdb::GridType::Double: return "double";
    case nanovdb::GridType::Int32: return "int32";
    case nanovdb::GridType::Int64: return "int64";
    case nanovdb::GridType::Vec3f: return "vec3s";
    case nanovdb::GridType::Vec3d: return "vec3d";
    case nanovdb::GridType::Mask: return "mask";
    case nanovdb::GridType::Boolean: return "bool";
    default:  // toStr indexes a table: a corrupt type must stay in its range
      return uint32_t(t) < uint32_t(nanovdb::GridType::End) ? std::string("nanovdb ") + nanovdb::toStr(t)
                                                             : "unknown type " + std::to_string(uint32_t(t));
  }
}

std::string nano_class_name(nanovdb::GridClass c) {
  switch (c) {
    case nanovdb::GridClass::LevelSet: return class_name(openvdb::GRID_LEVEL_SET);
    case nanovdb::GridClass::FogVolume: return class_name(openvdb::GRID_FOG_VOLUME);
    case nanovdb::GridClass::Staggered: return class_name(openvdb::GRID_STAGGERED);
    default: return class_name(openvdb::GRID_UNKNOWN);
  }
}

// The node tables of a NanoVDB grid lie within its buffer, every child offset lands on a node of
// the next level, and its checksum (when it has one) covers the nodes. For T = float, double.
template <class T>
void check_nano_grid(const std::string& path, const nanovdb::NanoGrid<T>& grid, uint64_t buffer_size) {
  auto bad = [&](const std::string& what) { throw InputError(path + ": NanoVDB grid '" + io::excerpt(grid.gridName()) + "': " + what); };
  if (!grid.isValid() || grid.gridSize() != buffer_size) bad("bad grid header (corrupted?)");
  const auto& tree = grid.tree();
  const uint64_t tree_at = sizeof(nanovdb::GridData);  // the tree follows the grid header (no blind data before it)
  if (grid.blindDataCount() != 0 && grid.data()->mBlindMetadataOffset < int64_t(tree_at)) bad("bad blind data offset (corrupted?)");
  const uint64_t room = buffer_size - tree_at;
  auto within = [&](uint64_t offset, uint64_t count, uint64_t size) {
    return offset <= room && count <= (room - offset) / std::max<uint64_t>(size, 1);
  };
  const auto* td = tree.data();
  for (int level = 0; level < 4; ++level)
    if (td->mNodeOffset[level] % NANOVDB_DATA_ALIGNMENT) bad("a misaligned node table (corrupted?)");
  using Leaf = nanovdb::NanoLeaf<T>;
  using Lower = nanovdb::NanoLower<T>;
  using Upper = nanovdb::NanoUpper<T>;
  using Root = nanovdb::NanoRoot<T>;
  if ((td->mNodeCount[0] && !within(td->mNodeOffset[0], td->mNodeCount[0], sizeof(Leaf))) ||
      (td->mNodeCount[1] && !within(td->mNodeOffset[1], td->mNodeCount[1], sizeof(Lower))) ||
      (td->mNodeCount[2] && !within(td->mNodeOffset[2], td->mNodeCount[2], sizeof(Upper))) ||
      !within(td->mNodeOffset[3], 1, sizeof(Root)))
    bad("node tables outside the grid (corrupted?)");
  const Root& root = tree.root();
  if (!within(td->mNodeOffset[3], 1, Root::memUsage(root.tileCount()))) bad("root table outside the grid (corrupted?)");
  if (!grid.isBreadthFirst()) bad("not in breadth-first layout (NanoVDB's own writers always produce it)");
  // The checksum NanoVDB writes by default covers the header and root only, not the nodes: every
  // child offset must land on a node of the next level's table, else nanoToOpenVDB would follow
  // it anywhere.
  auto lands_in = [&](const void* from, int64_t offset, const void* table, uint32_t count, size_t node_size) {
    const auto at = reinterpret_cast<intptr_t>(from) + intptr_t(offset), begin = reinterpret_cast<intptr_t>(table);
    return count > 0 && at >= begin && at < begin + intptr_t(uint64_t(count) * node_size) && (at - begin) % intptr_t(node_size) == 0;
  };
  const char* tree_base = reinterpret_cast<const char*>(td);
  const void* uppers = tree_base + td->mNodeOffset[2];
  const void* lowers = tree_base + td->mNodeOffset[1];
  const void* leaves = tree_base + td->mNodeOffset[0];
  const auto* rd = root.data();
  for (uint32_t i = 0; i < rd->mTableSize; ++i)
    if (rd->tile(i)->isChild() && !lands_in(rd, rd->tile(i)->child, uppers, td->mNodeCount[2], sizeof(Upper)))
      bad("a root tile points outside the node table (corrupted?)");
  auto check_children = [&](const auto* nodes, uint32_t count, const void* children, uint32_t child_count, size_t child_size) {
    for (uint32_t n = 0; n < count; ++n) {
      const auto* d = nodes[n].data();
      for (uint32_t c = 0; c < d->mChildMask.bitCount(); ++c)
        if (d->mChildMask.isOn(c) && !lands_in(d, d->mTable[c].child, children, child_count, child_size))
          bad("a node points outside the node table (corrupted?)");
    }
  };
  check_children(reinterpret_cast<const Upper*>(uppers), td->mNodeCount[2], lowers, td->mNodeCount[1], sizeof(Lower));
  check_children(reinterpret_cast<const Lower*>(lowers), td->mNodeCount[1], leaves, td->mNodeCount[0], sizeof(Leaf));
  if (!nanovdb::validateChecksum(grid, nanovdb::ChecksumMode::Full)) bad("checksum mismatch (corrupted)");
}

// The handle's grid as type T, or null. Not GridHandle::grid<T>(), which walks the buffer by
// the grid's own (unchecked) index and count fields.
template <class T>
const nanovdb::NanoGrid<T>* nano_grid(const nanovdb::GridHandle<nanovdb::HostBuffer>& h) {
  const auto* m = h.gridMetaData();
  if (!m || h.size() < sizeof(nanovdb::GridData) || m->gridType() != nanovdb::mapToGridType<T>()) return nullptr;
  return reinterpret_cast<const nanovdb::NanoGrid<T>*>(h.data());
}

}  // namespace

FileGrids read_nvdb_file(const std::string& path, const LoadOptions& options, bool choose) {
  initialize_openvdb();
  const std::string bytes = read_whole_file(path);
  check_nvdb_layout(path, bytes);
  return guarded(path, [&] {
    FileGrids out;
    std::istringstream in(bytes);
    const auto handles = nanovdb::io::readGrids<nanovdb::HostBuffer>(in);
    for (const auto& h : handles) {
      const nanovdb::GridMetaData* m = h.gridMetaData();
      if (!m || !m->isValid()) throw InputError(path + ": a NanoVDB grid with a bad header (corrupted?)");
      VdbGridInfo info;
      info.name = std::string(m->shortGridName(), strnlen(m->shortGridName(), nanovdb::GridData::MaxNameSize));
      info.type = nano_type_name(m->gridType());
      info.grid_class = nano_class_name(m->gridClass());
      info.active_voxels = m->activeVoxelCount();  // tree header: within the buffer (check_nvdb_layout)
      // The index box lives in the root: only after its grid's node tables are checked (the
      // float and double grids volrender reads; other types list without a box).
      bool checked = false;
      if (const auto* g = nano_grid<float>(h)) check_nano_grid(path, *g, h.size()), checked = true;
      if (const auto* d = nano_grid<double>(h)) check_nano_grid(path, *d, h.size()), checked = true;
      info.box_known = checked;
      const auto box = checked ? m->indexBBox() : nanovdb::CoordBBox();
      info.empty = !checked || info.active_voxels == 0 || box.empty();
      if (!info.empty) {
        info.box_min = glm::ivec3(box.min()[0], box.min()[1], box.min()[2]);
        info.box_max = glm::ivec3(box.max()[0], box.max()[1], box.max()[2]);
      }
      const auto vs = m->voxelSize();
      info.voxel_size = glm::dvec3(vs[0], vs[1], vs[2]);
      info.transform = "NanoVDB map";
      out.listing.push_back(info);
    }
    if (choose) {
      out.chosen_index = choose_grid(path, out.listing, options.grid);
      const auto& h = handles[out.chosen_index];
      if (const auto* g = nano_grid<float>(h)) {
        out.chosen = nanovdb::nanoToOpenVDB(*g);
      } else if (const auto* d = nano_grid<double>(h)) {
        out.chosen = nanovdb::nanoToOpenVDB(*d);
      } else {
        throw InputError(path + ": grid '" + out.listing[out.chosen_index].name + "' is not a float or double grid");
      }
      // Its listing from the converted grid: exact box and transform, as for .vdb. The tree
      // header's voxel count and the root's box (within NanoVDB's default, partial checksum)
      // must agree with the nodes, which only a full checksum covers.
      VdbGridInfo exact = describe(*out.chosen);
      const VdbGridInfo& stored = out.listing[out.chosen_index];
      exact.name = stored.name;
      const glm::ivec3 box[2] = {stored.box_min, stored.box_max};
      check_tree_agrees(path, exact, stored.active_voxels, stored.empty ? nullptr : box, "its NanoVDB tree and root headers");
      out.listing[out.chosen_index] = exact;
      // The channels asked for, converted too (a colour grid is refused, below; a grid `color`
      // that is not a vector grid is no colour).
      const std::vector<std::string> wanted = wanted_grids(options);
      for (size_t w = 0; w < wanted.size(); ++w) {
        const size_t i = find_grid(out.listing, wanted[w]);
        openvdb::GridBase::Ptr g;
        const bool color = options.read_color && w + 1 == wanted.size();
        if (i < handles.size()) {
          const auto& wh = handles[i];
          if (color) {
            // Converting a vector grid would cost this file ~13 s more of build (nanoToOpenVDB
            // and the node checks for Vec3f): refused instead, the scalar channels are read.
            if (out.listing[i].type.rfind("vec", 0) == 0)
              throw InputError(path + ": grid 'color': volrender reads colour grids from .vdb files, not .nvdb (convert the "
                                      "file to .vdb for its colour; scalar channels are read from either)");
          } else if (const auto* f = nano_grid<float>(wh)) {
            g = nanovdb::nanoToOpenVDB(*f);
          } else if (const auto* d = nano_grid<double>(wh)) {
            g = nanovdb::nanoToOpenVDB(*d);
          } else {
            throw channel_type_error(path, wanted[w], out.listing[i].type);
          }
        }
        out.wanted.push_back(g);
      }
    }
    return out;
  });
}

}  // namespace vdb

namespace formats {

using namespace vdb;  // this folder's internals (grid.h)

StoredGrid read_nvdb(const std::string& path, const LoadOptions& options, StoredExtras* extras) {
  return guarded(path, [&] {
    const FileGrids files = read_nvdb_file(path, options, true);
    StoredGrid out = dense_whole(path, files.chosen, options, "nvdb");
    if (extras) resample_extras(path, files, read_box(path, *files.chosen, options), options, *extras);
    return out;
  });
}

}  // namespace formats

}  // namespace vr
