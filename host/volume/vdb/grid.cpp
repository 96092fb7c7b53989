// One grid, whatever the file (grid.h): listing, choice, placement and dense copy; and what vdb.h
// offers besides the readers: the grid listing of `volrender info` and a grid's extent for a
// sequence's union box, from either format (here rather than in a file of their own: every file
// of this folder that includes OpenVDB's headers costs seconds of build).
#include "volume/vdb/grid.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>

#include "util/path.h"

namespace vr::vdb {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

bool is_scalar_type(const std::string& type) {
  return type == "float" || type == "double" || type == "int32" || type == "int64" || type == "half";
}
bool is_readable_type(const std::string& type) { return type == "float" || type == "double"; }

std::string list_names(const std::vector<VdbGridInfo>& grids, bool scalar_only) {
  std::string s;
  for (const auto& g : grids) {
    if (scalar_only && !is_scalar_type(g.type)) continue;
    s += (s.empty() ? "" : ", ") + g.name + " (" + g.type + ")";
  }
  return s.empty() ? "none" : s;
}

std::string box_text(const glm::ivec3& lo, const glm::ivec3& hi) {
  auto c = [](const glm::ivec3& v) { return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z); };
  return c(lo) + ".." + c(hi);
}

// Dense copy of a float or double grid over `box`: the background everywhere, then every active
// voxel and tile inside the box (inactive values are not data: they read as the background).
template <class GridT>
void fill_dense(const GridT& grid, const openvdb::CoordBBox& box, StoredGrid& out) {
  using V = typename GridT::ValueType;
  const glm::ivec3 d = out.dims;
  const size_t n = out.voxel_count();
  out.bytes.resize(n * sizeof(V));
  const V bg = grid.background();
  for (size_t i = 0; i < n; ++i) out.set<V>(i, bg);
  for (auto it = grid.cbeginValueOn(); it; ++it) {
    openvdb::CoordBBox b;
    it.getBoundingBox(b);
    b.intersect(box);
    if (b.empty()) continue;
    const V v = *it;
    for (int z = b.min().z(); z <= b.max().z(); ++z)
      for (int y = b.min().y(); y <= b.max().y(); ++y)
        for (int x = b.min().x(); x <= b.max().x(); ++x) {
          const size_t i = size_t(x - box.min().x()) + size_t(d.x) * (size_t(y - box.min().y()) + size_t(d.y) * size_t(z - box.min().z()));
          out.set<V>(i, v);
        }
  }
}

// Fills `out` over `fill` from a float or double grid.
void fill_values(const std::string& path, const openvdb::GridBase::Ptr& g, const openvdb::CoordBBox& fill, StoredGrid& out) {
  if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) {
    out.dtype = DType::float32;
    fill_dense(*f, fill, out);
  } else if (auto d = openvdb::gridPtrCast<openvdb::DoubleGrid>(g)) {
    out.dtype = DType::float64;
    fill_dense(*d, fill, out);
  } else {
    throw InputError(path + ": grid '" + g->getName() + "' is not a float or double grid");
  }
}


}  // namespace

void initialize_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

std::string class_name(openvdb::GridClass c) { return openvdb::GridBase::gridClassToString(c); }

VdbGridInfo describe(const openvdb::GridBase& g) {
  VdbGridInfo info;
  info.name = g.getName();
  info.type = g.valueType();
  info.grid_class = class_name(g.getGridClass());
  info.saved_as_half = g.saveFloatAsHalf();
  info.active_voxels = g.activeVoxelCount();
  const openvdb::CoordBBox box = g.evalActiveVoxelBoundingBox();
  info.empty = box.empty();
  if (!info.empty) {
    info.box_min = glm::ivec3(box.min().x(), box.min().y(), box.min().z());
    info.box_max = glm::ivec3(box.max().x(), box.max().y(), box.max().z());
  }
  const openvdb::Vec3d vs = g.voxelSize();
  info.voxel_size = glm::dvec3(vs.x(), vs.y(), vs.z());
  info.transform = g.transform().mapType();
  return info;
}

size_t choose_grid(const std::string& path, const std::vector<VdbGridInfo>& grids, const std::string& requested) {
  auto find = [&](const std::string& name) {
    for (size_t i = 0; i < grids.size(); ++i)
      if (grids[i].name == name) return i;
    return grids.size();
  };
  size_t i = grids.size();
  if (!requested.empty()) {
    i = find(requested);
    if (i == grids.size())
      throw InputError(path + ": no grid named '" + requested + "' (grids: " + list_names(grids, false) + ")");
  } else {
    i = find("density");
    if (i == grids.size()) {
      size_t scalars = 0;
      for (size_t k = 0; k < grids.size(); ++k)
        if (is_scalar_type(grids[k].type)) ++scalars, i = k;
      if (scalars == 0) throw InputError(path + ": no scalar grid to render (grids: " + list_names(grids, false) + ")");
      if (scalars > 1)
        throw InputError(path + ": several scalar grids and none named 'density': " + list_names(grids, true) +
                         "; pick one with --grid NAME");
    }
  }
  const VdbGridInfo& g = grids[i];
  if (g.type.rfind("vec", 0) == 0)
    throw InputError(path + ": grid '" + g.name + "' is a vector grid (" + g.type +
                     "): volrender renders scalar grids; pick one with --grid NAME (scalar grids: " + list_names(grids, true) + ")");
  if (!is_readable_type(g.type))
    throw InputError(path + ": grid '" + g.name + "' holds " + g.type + " values: volrender reads float and double grids");
  if (g.grid_class == class_name(openvdb::GRID_LEVEL_SET))
    throw InputError(path + ": grid '" + g.name +
                     "' is a level set (signed distances, not densities): convert it to a fog volume first "
                     "(openvdb::tools::sdfToFogVolume, Houdini's VDB Convert to 'Fog Volume', Blender's Mesh to Volume)");
  return i;
}

void axis_aligned_map(const std::string& path, const openvdb::GridBase& g, glm::dvec3& spacing, glm::dvec3& translation) {
  const openvdb::math::Transform& t = g.transform();
  const std::string what = path + ": grid '" + g.getName() + "'";
  if (!t.isLinear())
    throw InputError(what + " has a frustum transform (" + t.mapType() + "): volrender reads axis-aligned grids only");
  const openvdb::Mat4d m = t.baseMap()->getAffineMap()->getMat4();  // row vectors: world = (i,j,k,1) * m
  double largest = 0;
  for (int a = 0; a < 3; ++a) largest = std::max(largest, std::fabs(m(a, a)));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      if (r != c && std::fabs(m(r, c)) > 1e-12 * largest)
        throw InputError(what + " has a rotated or sheared transform (" + t.mapType() +
                         "): volrender reads axis-aligned grids only (scale and translation)");
  for (int a = 0; a < 3; ++a) {
    spacing[a] = m(a, a);
    translation[a] = m(3, a);
    if (!(spacing[a] > 0))
      throw InputError(what + " has a mirrored or degenerate transform (voxel size " + num(m(0, 0)) + " " + num(m(1, 1)) + " " +
                       num(m(2, 2)) + "): volrender needs positive scales");
  }
}


// A grid's tree, read in full (`tree`), against what the file says of it apart from the tree
// (`stored`): its active voxel count and, where `stored_box`, its active box. They differ only
// in a corrupted file: one flipped bit of a child or value mask adds nodes or active tiles
// anywhere, which can stretch the box to a billion voxels (4 GiB of dense copy) in a file of a
// few kilobytes.
void check_tree_agrees(const std::string& path, const VdbGridInfo& tree, uint64_t stored_count, const glm::ivec3* stored_box,
                       const char* stored_what) {
  bool agree = tree.active_voxels == stored_count;
  if (agree && stored_box && !tree.empty) agree = tree.box_min == stored_box[0] && tree.box_max == stored_box[1];
  if (agree) return;
  throw InputError(path + ": grid '" + io::excerpt(tree.name) + "': its tree (" + std::to_string(tree.active_voxels) +
                   " active voxels" + (tree.empty ? "" : " in " + box_text(tree.box_min, tree.box_max)) + ") disagrees with " +
                   stored_what + " (" + std::to_string(stored_count) + " active voxels" +
                   (stored_box ? " in " + box_text(stored_box[0], stored_box[1]) : "") + "): corrupted");
}


openvdb::CoordBBox read_box(const std::string& path, const openvdb::GridBase& g, const LoadOptions& options) {
  if (options.index_box) {
    const auto& b = *options.index_box;
    return openvdb::CoordBBox(openvdb::Coord(b[0], b[1], b[2]), openvdb::Coord(b[3], b[4], b[5]));
  }
  const openvdb::CoordBBox box = g.evalActiveVoxelBoundingBox();
  if (box.empty())
    throw InputError(path + ": grid '" + g.getName() + "' has no active voxels (nothing to render; --vdb-box gives a box to read)");
  return box;
}


StoredGrid dense_grid(const std::string& path, const openvdb::GridBase& placement, const openvdb::CoordBBox& box,
                      const LoadOptions& options, const char* format, const ReadValues& values, uint64_t* active_read) {
  glm::dvec3 spacing, translation;
  axis_aligned_map(path, placement, spacing, translation);
  const openvdb::Coord size = box.dim();
  checked_voxel_count(path + ": grid '" + placement.getName() + "'", size.x(), size.y(), size.z(), options.limits);
  StoredGrid out;
  out.name = path;
  out.format = format;
  out.dims = glm::ivec3(size.x(), size.y(), size.z());
  out.spacing = spacing;
  out.origin = translation + glm::dvec3(box.min().x(), box.min().y(), box.min().z()) * spacing;
  out.values_are_densities = true;  // fog volumes hold densities: kept as stored, like the report's .bin
  // A region read (options.region): only that part of the box becomes dense.
  openvdb::CoordBBox fill = box;
  if (options.region) {
    const VoxelBox r = options.region(out.dims, spacing);
    check_region(path, r, out.dims);
    fill = openvdb::CoordBBox(box.min() + openvdb::Coord(r.lo.x, r.lo.y, r.lo.z),
                              box.min() + openvdb::Coord(r.hi.x, r.hi.y, r.hi.z));
    out.region = r;
    out.whole_dims = out.dims;
    out.dims = r.dims();
  }
  const openvdb::GridBase::Ptr g = values(fill);
  if (active_read) *active_read = g->activeVoxelCount();
  fill_values(path, g, fill, out);
  return out;
}

StoredGrid dense_whole(const std::string& path, const openvdb::GridBase::Ptr& g, const LoadOptions& options, const char* format,
                       uint64_t* active_read) {
  return dense_grid(path, *g, read_box(path, *g, options), options, format, [&](const openvdb::CoordBBox&) { return g; },
                    active_read);
}

std::vector<std::string> wanted_grids(const LoadOptions& options) {
  std::vector<std::string> names;
  for (const ChannelSpec& c : options.channels)
    if (c.file.empty()) names.push_back(c.name);
  if (options.read_color) names.push_back("color");
  return names;
}

size_t find_grid(const std::vector<VdbGridInfo>& listing, const std::string& name) {
  for (size_t i = 0; i < listing.size(); ++i)
    if (listing[i].name == name) return i;
  return listing.size();
}

InputError channel_type_error(const std::string& path, const std::string& name, const std::string& type) {
  return InputError(path + ": grid '" + name + "' holds " + type + " values: a channel is a float or double grid");
}

namespace {

// `grid` at the voxels of `box` in `to`'s index space, x fastest (resample_extras): put(i, sum)
// receives each sample, summed as `Sum` (double, or Vec3d for vector grids).
template <class GridT, class Sum, class Put>
void resample(const GridT& grid, const openvdb::math::Transform& to, const openvdb::CoordBBox& box, Put put) {
  using V = typename GridT::ValueType;
  const auto acc = grid.getConstAccessor();
  const V bg = grid.background();
  const openvdb::math::Transform& from = grid.transform();
  // Inactive values are not data (as in fill_dense): they read as the background.
  auto value = [&](const openvdb::Coord& c) {
    V v;
    return Sum(acc.probeValue(c, v) ? v : bg);
  };
  const openvdb::Coord d = box.dim();
  size_t i = 0;
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x, ++i) {
        openvdb::Vec3d p = from.worldToIndex(to.indexToWorld(box.min() + openvdb::Coord(x, y, z)));
        openvdb::Coord c0;
        openvdb::Vec3d f;
        bool far = false;
        for (int a = 0; a < 3; ++a) {
          const double r = std::round(p[a]);
          if (std::fabs(p[a] - r) < 1e-6) p[a] = r;  // a voxel of the same lattice, off by rounding: exact
          far = far || !(std::fabs(p[a]) < 1e9);     // no int coordinate: outside every tree
          const double fl = std::floor(p[a]);
          c0[a] = far ? 0 : int(fl);
          f[a] = p[a] - fl;
        }
        if (far) {
          put(i, Sum(bg));
          continue;
        }
        Sum sum(0.0);
        for (int corner = 0; corner < 8; ++corner) {
          double w = 1.0;
          openvdb::Coord c = c0;
          for (int a = 0; a < 3; ++a) {
            const bool up = (corner >> a) & 1;
            w *= up ? f[a] : 1.0 - f[a];
            if (up) c[a] += 1;
          }
          if (w != 0.0) sum += value(c) * w;
        }
        put(i, sum);
      }
}

}  // namespace

void resample_extras(const std::string& path, const FileGrids& files, const openvdb::CoordBBox& box, const LoadOptions& options,
                     StoredExtras& out) {
  const std::vector<std::string> names = wanted_grids(options);
  const openvdb::GridBase& density = *files.chosen;
  const openvdb::math::Transform& to = density.transform();
  glm::dvec3 spacing, translation;
  axis_aligned_map(path, density, spacing, translation);
  const openvdb::Coord d = box.dim();
  const size_t n = size_t(d.x()) * size_t(d.y()) * size_t(d.z());
  for (size_t w = 0; w < names.size(); ++w) {
    const openvdb::GridBase::Ptr& g = files.wanted.at(w);
    if (options.read_color && w + 1 == names.size()) {
      // The colour grid, where the file has a vector one (a scalar grid named `color` is none).
      std::vector<glm::vec3> color(n);
      auto put = [&](size_t i, const openvdb::Vec3d& v) { color[i] = glm::vec3(float(v.x()), float(v.y()), float(v.z())); };
      if (auto s3 = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) resample<openvdb::Vec3SGrid, openvdb::Vec3d>(*s3, to, box, put);
      else if (auto d3 = openvdb::gridPtrCast<openvdb::Vec3DGrid>(g)) resample<openvdb::Vec3DGrid, openvdb::Vec3d>(*d3, to, box, put);
      else continue;
      std::vector<float> flat(3 * n);
      std::memcpy(flat.data(), color.data(), flat.size() * sizeof(float));
      check_finite(flat, path + ": grid 'color'", options);
      std::memcpy(color.data(), flat.data(), flat.size() * sizeof(float));
      out.color = std::move(color);
      continue;
    }
    if (!g)
      throw InputError(path + ": no grid named '" + names[w] + "' for --channel " + names[w] + " (grids: " +
                       list_names(files.listing, false) + ")");
    Channel c;
    c.name = names[w];
    c.values.resize(n);
    auto put = [&](size_t i, double v) { c.values[i] = float(v); };
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) {
      c.source.dtype = "float32";
      resample<openvdb::FloatGrid, double>(*f, to, box, put);
    } else if (auto d64 = openvdb::gridPtrCast<openvdb::DoubleGrid>(g)) {
      c.source.dtype = "float64";
      resample<openvdb::DoubleGrid, double>(*d64, to, box, put);
    } else {
      throw channel_type_error(path, names[w], g->valueType());
    }
    check_finite(c.values, path + ": grid '" + names[w] + "'", options);
    c.source.name = path;
    c.source.format = lower_extension(path);
    c.source.file_spacing = spacing;
    c.source.file_origin = translation + glm::dvec3(box.min().x(), box.min().y(), box.min().z()) * spacing;
    const glm::vec2 r = value_range(c.values);
    c.source.raw_min = r.x;
    c.source.raw_max = r.y;
    if (!(g->transform() == to)) c.source.mapping = "as stored, resampled trilinearly at the density grid's voxels";
    out.channels.push_back(std::move(c));
  }
}

}  // namespace vr::vdb

namespace vr {
using namespace vdb;  // this folder's internals (grid.h)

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
