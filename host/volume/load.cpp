// Format dispatch (options, extension, content), the report's `.bin` and headerless raw
// readers, the NaN/Inf policy, and the mapping from stored values to densities.
#include "volume/load.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>

#include "util/error.h"
#include "util/interrupt.h"
#include "util/path.h"
#include "volume/formats.h"
#include "volume/header_io.h"
#include "volume/payload.h"
#include "volume/vdb.h"

namespace vr {
namespace {


// Little-endian decode, independent of the host's byte order.
int32_t le_i32(const unsigned char* p) { return int32_t(uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24); }
float le_f32(const unsigned char* p) {
  const uint32_t u = uint32_t(le_i32(p));
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

constexpr long long kBinHeader = 24;

// The format of a file without a known extension, from its first bytes.
std::string sniff_format(const std::string& path, const LoadOptions& options) {
  long long size = 0;
  std::ifstream in = io::open_input(path, path, size);
  std::string head(256, '\0');
  in.read(&head[0], std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  if (io::starts_with(head, "NRRD000")) return "nrrd";
  if (head.size() >= 8 && head.compare(0, 8, std::string(" BDV\0\0\0\0", 8)) == 0) return "vdb";  // OPENVDB_MAGIC, little-endian int64
  if (io::starts_with(head, "NanoVDB0")) return "nvdb";
  if (io::starts_with(io::lower(head), "# vtk datafile version")) return "vtk";
  const std::string first = io::lower(io::trim(head.substr(0, head.find('\n'))));
  for (const char* key : {"objecttype", "objectsubtype", "ndims", "comment", "dimsize"})
    if (io::starts_with(first, key) && io::trim(first.substr(std::strlen(key))).rfind('=', 0) == 0) return "metaimage";
  if (size >= kBinHeader) {
    const auto* p = reinterpret_cast<const unsigned char*>(head.data());
    const long long nx = le_i32(p), ny = le_i32(p + 4), nz = le_i32(p + 8);
    const long long max = options.limits.max_dim;
    if (nx > 0 && ny > 0 && nz > 0 && nx <= max && ny <= max && nz <= max && kBinHeader + 4 * nx * ny * nz == size) return "bin";
  }
  const std::string ext = lower_extension(path);
  throw InputError(path + ": unknown volume format" + (ext.empty() ? std::string() : " '." + ext + "'") +
                   " (not NRRD, MetaImage, VTK, OpenVDB, NanoVDB or .bin by its content; for headerless raw data give --dims and --dtype)");
}

std::string detect_format(const std::string& path, const LoadOptions& options) {
  const std::string ext = lower_extension(path);
  if (ext == "bin") return "bin";
  if (ext == "nrrd" || ext == "nhdr") return "nrrd";
  if (ext == "mhd" || ext == "mha") return "metaimage";
  if (ext == "vtk") return "vtk";
  if (ext == "vdb") return "vdb";
  if (ext == "nvdb") return "nvdb";
  if (ext == "raw") throw InputError(path + ": headerless raw data: give --dims X,Y,Z and --dtype TYPE");
  return sniff_format(path, options);
}

void check_geometry(const StoredGrid& g) {
  for (int a = 0; a < 3; ++a)
    if (!(g.spacing[a] > 0) || !std::isfinite(g.spacing[a]))
      throw InputError(g.name + ": spacing " + number(g.spacing.x) + " " + number(g.spacing.y) + " " + number(g.spacing.z) +
                       ": every spacing must be positive and finite");
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(g.origin[a]))
      throw InputError(g.name + ": origin " + number(g.origin.x) + " " + number(g.origin.y) + " " + number(g.origin.z) +
                       " is not finite");
}

void report_non_finite(size_t bad, const std::string& what, const LoadOptions& options) {
  if (bad && !options.nan_as)
    throw InputError(what + ": " + std::to_string(bad) + " NaN or Inf values (use --nan-as V to replace them)");
}

}  // namespace

void check_finite(std::vector<float>& values, const std::string& what, const LoadOptions& options) {
  size_t bad = 0;
  for (float& v : values)
    if (!std::isfinite(v)) {
      ++bad;
      if (options.nan_as) v = *options.nan_as;
    }
  report_non_finite(bad, what, options);
}

void check_finite(StoredGrid& grid, const LoadOptions& options) {
  size_t bad = 0;
  visit_dtype(grid.dtype, [&](auto tag) {
    using T = decltype(tag);
    if constexpr (std::is_floating_point_v<T>) {
      const size_t n = grid.voxel_count();
      for (size_t i = 0; i < n; ++i)
        if (!std::isfinite(grid.get<T>(i))) {
          ++bad;
          if (options.nan_as) grid.set<T>(i, T(*options.nan_as));
        }
    }
  });
  report_non_finite(bad, grid.name, options);
}

namespace formats {

StoredGrid read_bin(const std::string& path, const LoadOptions& options) {
  long long file_size = 0;
  std::ifstream in = io::open_input(path, path, file_size);
  unsigned char header[kBinHeader];
  if (file_size < kBinHeader || !in.read(reinterpret_cast<char*>(header), kBinHeader))
    throw InputError(path + ": truncated .bin header (" + std::to_string(file_size) + " bytes, need 24)");
  const long long nx = le_i32(header), ny = le_i32(header + 4), nz = le_i32(header + 8);
  const double L[3] = {le_f32(header + 12), le_f32(header + 16), le_f32(header + 20)};
  checked_voxel_count(path, nx, ny, nz, options.limits);
  for (double l : L)
    if (!(l > 0) || !std::isfinite(l)) throw InputError(path + ": physical size must be positive and finite");
  if (nx < 2) throw InputError(path + ": nx must be at least 2 (spacing is Lx/(nx-1))");
  StoredGrid g;
  g.name = path;
  g.format = "bin";
  g.dtype = DType::float32;
  g.dims = glm::ivec3(int(nx), int(ny), int(nz));
  g.spacing = glm::dvec3(L[0] / double(nx - 1));  // one spacing on every axis, as the report's loader does
  g.values_are_densities = true;
  io::PayloadSpec payload;
  payload.what = path;
  payload.files.push_back({path, kBinHeader});
  io::read_payload(payload, g, options.region);
  return g;
}

StoredGrid read_raw(const std::string& path, const LoadOptions& options) {
  const RawOptions& raw = options.raw;
  if (!raw.dims || raw.dtype.empty())
    throw InputError(path + ": headerless raw input needs both --dims X,Y,Z and --dtype TYPE");
  const auto dtype = parse_dtype(raw.dtype);
  if (!dtype) throw InputError(path + ": --dtype '" + raw.dtype + "' is not a known type");
  if (raw.endian != "little" && raw.endian != "big") throw InputError(path + ": --endian '" + raw.endian + "' must be little or big");
  if (raw.header_bytes < 0) throw InputError(path + ": --header-bytes must not be negative");
  const auto& d = *raw.dims;
  checked_voxel_count(path, d[0], d[1], d[2], options.limits);
  StoredGrid g;
  g.name = path;
  g.format = "raw";
  g.dtype = *dtype;
  g.dims = glm::ivec3(int(d[0]), int(d[1]), int(d[2]));
  if (raw.spacing) g.spacing = glm::dvec3((*raw.spacing)[0], (*raw.spacing)[1], (*raw.spacing)[2]);
  io::PayloadSpec payload;
  payload.what = path;
  payload.files.push_back({path, 0});
  payload.byte_skip = raw.header_bytes;
  payload.big_endian = raw.endian == "big";
  io::read_payload(payload, g, options.region);
  return g;
}

}  // namespace formats

namespace {

std::string dims_text(glm::ivec3 d) { return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z); }
std::string vec_text(glm::dvec3 v) { return number(v.x) + " " + number(v.y) + " " + number(v.z); }

// Spacing and origin as one header gives them, written by another: equal to rounding.
bool same_placement(glm::dvec3 a, glm::dvec3 b, double scale) {
  for (int i = 0; i < 3; ++i)
    if (!(std::fabs(a[i] - b[i]) <= 1e-9 * std::max({std::fabs(a[i]), std::fabs(b[i]), scale}))) return false;
  return true;
}

// The checks every channel request gets before anything is read.
void check_channel_requests(const std::string& path, const LoadOptions& options, bool vdb) {
  if (options.channels.empty()) return;
  if (options.region) throw InputError("--channel: channels are not carried by --distribute bricks (region reads)");
  std::vector<Channel> seen;
  for (const ChannelSpec& c : options.channels) {
    const std::string what = "--channel " + c.name + (c.file.empty() ? "" : "=" + c.file);
    check_channel_name(what, c.name, seen);
    if (c.file.empty() && !vdb)
      throw InputError(what + ": name a file (NAME=FILE): only a .vdb or .nvdb volume has grids of its own (" + path + ")");
    seen.push_back(Channel{c.name, {}, {}});
  }
}

// The channels given by file, read with the volume's file options (format by extension, the same
// raw layout, --nan-as, --vdb-box), merged with the VDB grids' in the order given.
void read_channel_files(const StoredGrid& density, const LoadOptions& options, StoredExtras& extras) {
  LoadOptions o = options;
  o.channels.clear();
  o.read_color = false;
  o.grid.clear();  // a VDB channel file: its density grid, else its only scalar grid
  std::vector<Channel> from_grids = std::move(extras.channels);
  extras.channels.clear();
  size_t next_grid = 0;
  for (const ChannelSpec& c : options.channels) {
    if (c.file.empty()) {
      extras.channels.push_back(std::move(from_grids.at(next_grid++)));
      continue;
    }
    throw_if_interrupted();
    extras.channels.push_back(channel_from_grid(c.name, "--channel " + c.name + "=" + c.file, load_stored_grid(c.file, o), density));
  }
}

}  // namespace

void check_channel_name(const std::string& what, const std::string& name, const std::vector<Channel>& taken) {
  if (name.empty() || name.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.-") != std::string::npos)
    throw InputError(what + ": a channel name is letters, digits, '_', '.' and '-' (got '" + io::excerpt(name) + "')");
  if (name == "density") throw InputError(what + ": 'density' is the volume itself, not a channel");
  for (const Channel& c : taken)
    if (c.name == name) throw InputError(what + ": a second channel named '" + name + "'");
}

// Where a grid came from and its stored range, as `info` reports it (mapping: "as stored").
static VolumeSource source_of(const StoredGrid& grid) {
  VolumeSource src;
  src.name = grid.name;
  src.format = grid.format;
  src.dtype = dtype_name(grid.dtype);
  src.file_spacing = grid.spacing;
  src.file_origin = grid.origin;
  const auto [lo, hi] = stored_range(grid);
  src.raw_min = lo;
  src.raw_max = hi;
  return src;
}

Channel channel_from_grid(const std::string& name, const std::string& what, const StoredGrid& grid, const StoredGrid& density) {
  if (grid.dims != density.dims)
    throw InputError(what + ": dims " + dims_text(grid.dims) + " differ from the volume's " + dims_text(density.dims));
  const double scale = std::max({density.spacing.x, density.spacing.y, density.spacing.z});
  if (!same_placement(grid.spacing, density.spacing, scale))
    throw InputError(what + ": spacing " + vec_text(grid.spacing) + " differs from the volume's " + vec_text(density.spacing));
  if (!same_placement(grid.origin, density.origin, scale))
    throw InputError(what + ": origin " + vec_text(grid.origin) + " differs from the volume's " + vec_text(density.origin));
  Channel c;
  c.name = name;
  c.source = source_of(grid);
  const size_t n = grid.voxel_count();
  c.values.resize(n);
  visit_dtype(grid.dtype, [&](auto tag) {
    using T = decltype(tag);
    for (size_t i = 0; i < n; ++i) c.values[i] = float(grid.get<T>(i));
  });
  return c;
}

StoredGrid load_stored_grid(const std::string& path, const LoadOptions& options, StoredExtras* extras) {
  const RawOptions& raw = options.raw;
  const bool raw_input = raw.dims || !raw.dtype.empty();
  if (!raw_input && (raw.spacing || raw.header_bytes != 0))
    throw InputError(path + ": --spacing and --header-bytes apply only to headerless raw input (with --dims and --dtype)");
  if (options.nan_as && !std::isfinite(*options.nan_as)) throw InputError("--nan-as: V must be a finite number");
  if (!extras && !options.channels.empty())  // a caller that would drop them
    throw InputError(options.region ? "--channel: channels are not carried by --distribute bricks (region reads)"
                                    : "--channel does not apply here (this reads the density only)");
  const std::string format = raw_input ? "raw" : detect_format(path, options);
  const bool vdb = format == "vdb" || format == "nvdb";
  if (!vdb && (!options.grid.empty() || options.index_box))
    throw InputError(path + ": --grid and --vdb-box apply only to OpenVDB and NanoVDB input (.vdb, .nvdb)");
  check_channel_requests(path, options, vdb);
  StoredGrid g = format == "raw"         ? formats::read_raw(path, options)
                 : format == "bin"       ? formats::read_bin(path, options)
                 : format == "nrrd"      ? formats::read_nrrd(path, options)
                 : format == "metaimage" ? formats::read_metaimage(path, options)
                 : format == "vdb"       ? formats::read_vdb(path, options, extras)
                 : format == "nvdb"      ? formats::read_nvdb(path, options, extras)
                                         : formats::read_vtk(path, options);
  // Every reader reads by region (payload.cpp, vdb/); one that did not would be cropped here.
  if (options.region && !g.region) g = crop(g, options.region(g.dims, g.spacing));
  check_geometry(g);
  check_finite(g, options);
  if (extras && !options.channels.empty()) read_channel_files(g, options, *extras);
  return g;
}

Volume volume_from_grid(const StoredGrid& grid, const LoadOptions& options) {
  Volume v;
  v.dims = grid.dims;
  v.source = source_of(grid);
  const double raw_min = v.source.raw_min, raw_max = v.source.raw_max;
  // density = (value - lo) / span, clamped for a window.
  double lo = 0, span = 1;
  bool clamp = false;
  if (options.range) {
    lo = (*options.range)[0];
    const double hi = (*options.range)[1];
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) throw InputError("--range LO,HI: HI must be greater than LO");
    span = hi - lo;
    clamp = true;
    v.source.mapping = "window [" + number(lo) + ", " + number(hi) + "] -> [0, 1], clamped";
  } else if (grid.values_are_densities) {
    v.source.mapping = "as stored";
  } else if (raw_max > raw_min) {
    lo = raw_min;
    span = raw_max - raw_min;
    v.source.mapping = "min-max [" + number(raw_min) + ", " + number(raw_max) + "] -> [0, 1]";
  } else {
    lo = raw_min;  // a constant volume maps to 0
    v.source.mapping = "min-max: constant value " + number(raw_min) + " -> 0";
  }
  const size_t n = grid.voxel_count();
  v.density.resize(n);
  visit_dtype(grid.dtype, [&](auto tag) {
    using T = decltype(tag);
    for (size_t i = 0; i < n; ++i) {
      const double d = (double(grid.get<T>(i)) - lo) / span;
      v.density[i] = float(clamp ? std::clamp(d, 0.0, 1.0) : d);
    }
  });
  if (!grid.region) {
    place_in_world(v, options.world);
    return v;
  }
  // A region: placed by the whole grid (its normalised scale and origin), then moved to where
  // the region lies, its voxels at the whole volume's positions.
  Volume whole;
  whole.dims = grid.whole_dims;
  whole.source = v.source;
  place_in_world(whole, options.world);
  v.spacing = whole.spacing;
  v.origin = whole.position(grid.region->lo.x, grid.region->lo.y, grid.region->lo.z);
  v.brick_of = Volume::Whole{grid.whole_dims, grid.region->lo, whole.origin};
  return v;
}

Volume volume_from_memory(StoredGrid grid, const LoadOptions& options, std::vector<std::pair<std::string, StoredGrid>> channels) {
  checked_voxel_count(grid.name, grid.dims.x, grid.dims.y, grid.dims.z, options.limits);
  if (grid.bytes.size() != grid.voxel_count() * dtype_size(grid.dtype))
    throw InputError(grid.name + ": " + std::to_string(grid.bytes.size()) + " bytes do not hold the grid's voxels");
  if (options.nan_as && !std::isfinite(*options.nan_as)) throw InputError("--nan-as: V must be a finite number");
  check_geometry(grid);
  check_finite(grid, options);
  Volume v = volume_from_grid(grid, options);
  for (auto& [name, c] : channels) {
    const std::string what = grid.name + ": channel '" + name + "'";
    check_channel_name(what, name, v.channels);
    c.name = what;
    if (c.bytes.size() != c.voxel_count() * dtype_size(c.dtype))
      throw InputError(what + ": " + std::to_string(c.bytes.size()) + " bytes do not hold the grid's voxels");
    check_finite(c, options);
    v.channels.push_back(channel_from_grid(name, what, c, grid));
  }
  return v;
}

Volume load_bin(const std::string& path, const LoadOptions& options) {
  StoredGrid g = formats::read_bin(path, options);
  check_finite(g, options);
  return volume_from_grid(g, options);
}

Volume load_volume_file(const std::string& path, const LoadOptions& options) {
  StoredExtras extras;
  Volume v = volume_from_grid(load_stored_grid(path, options, &extras), options);
  v.channels = std::move(extras.channels);
  v.color = std::move(extras.color);
  return v;
}

namespace {

// A VDB series: every frame checked (read in full), one voxel size and transform, and the union
// of the active boxes (or options.index_box).
std::array<int, 6> vdb_sequence_box(const std::vector<std::string>& paths, const LoadOptions& options) {
  std::optional<VdbExtent> first;
  glm::ivec3 lo{0}, hi{0};
  bool any = false;
  for (const std::string& path : paths) {
    throw_if_interrupted();
    const VdbExtent e = vdb_extent(path, options);
    if (!first) {
      first = e;
    } else if (e.voxel_size != first->voxel_size || e.translation != first->translation) {
      throw InputError(path + ": --sequence of VDB files needs one voxel size and transform in every file: voxel size " +
                       number(e.voxel_size.x) + " " + number(e.voxel_size.y) + " " + number(e.voxel_size.z) + " at " +
                       number(e.translation.x) + " " + number(e.translation.y) + " " + number(e.translation.z) + ", not " +
                       number(first->voxel_size.x) + " " + number(first->voxel_size.y) + " " + number(first->voxel_size.z) +
                       " at " + number(first->translation.x) + " " + number(first->translation.y) + " " +
                       number(first->translation.z) + " as in " + paths[0]);
    }
    if (e.empty) continue;
    lo = any ? glm::min(lo, e.box_min) : e.box_min;
    hi = any ? glm::max(hi, e.box_max) : e.box_max;
    any = true;
  }
  if (options.index_box) return *options.index_box;
  if (!any) throw InputError(paths[0] + ": --sequence: no file has active voxels (--vdb-box gives a box to read)");
  return {lo.x, lo.y, lo.z, hi.x, hi.y, hi.z};
}

// The shared window of a series on one grid (see plan_sequence).
std::optional<std::array<double, 2>> sequence_window(const std::vector<std::string>& paths, const LoadOptions& options) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool all_densities = true;
  glm::ivec3 dims{0};
  glm::dvec3 spacing{0.0}, origin{0.0};
  for (size_t i = 0; i < paths.size(); ++i) {
    throw_if_interrupted();  // a long series is read here before any frame
    const StoredGrid g = load_stored_grid(paths[i], options);
    if (i == 0) {
      dims = g.dims;
      spacing = g.spacing;
      origin = g.origin;
    } else if (g.dims != dims || g.spacing != spacing || g.origin != origin) {
      auto text = [](glm::ivec3 d) { return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z); };
      throw InputError(paths[i] + ": --sequence needs the first file's grid in every file: " +
                       (g.dims != dims ? "dims " + text(g.dims) + ", not " + text(dims)
                                       : "same dims but another spacing or origin") + " as in " + paths[0]);
    }
    const auto [a, b] = stored_range(g);
    lo = std::min(lo, a);
    hi = std::max(hi, b);
    all_densities = all_densities && g.values_are_densities;
  }
  if (options.range) return options.range;
  if (all_densities || !(hi > lo)) return std::nullopt;
  return std::array<double, 2>{lo, hi};
}

}  // namespace

SequencePlan plan_sequence(const std::vector<std::string>& paths, const LoadOptions& options) {
  if (paths.empty()) throw InputError("--sequence: no files");
  // Each frame would need its own channel files: not carried yet.
  if (!options.channels.empty()) throw InputError("--channel does not apply to --sequence (one volume file and its channels)");
  size_t vdb_files = 0;
  for (const std::string& p : paths) vdb_files += (options.raw.dims || !options.raw.dtype.empty()) ? 0 : is_vdb_path(p);
  if (vdb_files != 0 && vdb_files != paths.size())
    throw InputError("--sequence: either every file or none is OpenVDB/NanoVDB (frames of other formats must share one grid)");
  SequencePlan plan;
  if (vdb_files != 0) {
    // The frames of a simulation grow: read each over the union box, so they share one grid.
    // VDB holds densities as stored: no window but --range.
    plan.index_box = vdb_sequence_box(paths, options);
    plan.window = options.range;
    return plan;
  }
  plan.window = sequence_window(paths, options);
  return plan;
}


}  // namespace vr
