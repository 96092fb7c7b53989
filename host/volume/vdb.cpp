// OpenVDB and NanoVDB input, and `.vdb` output: the only translation unit that includes their
// headers (see vdb.h).
//
// OpenVDB 10.0.1 trusts the lengths and offsets in a file's header: a corrupted string length
// makes it allocate gigabytes, a bad grid offset makes it seek anywhere. So before OpenVDB sees a
// file, check_vdb_layout() walks the header, the file's metadata, every grid descriptor and each
// grid's own metadata and transform name with our own bounds checks (reading those headers only:
// the trees are skipped by the descriptors' offsets), and only then is the file
// opened with openvdb::io::File, one per grid tree (read_vdb_file), and a tree read in full is
// checked against the grid statistics stored with it before its box is made dense. Anything
// OpenVDB still throws (std::exception and all openvdb::Exception types) becomes one InputError
// naming the file. NanoVDB files get the same treatment (check_nvdb_layout(), then the grid's
// node tables and its checksum) before nanoToOpenVDB() turns the chosen grid into an OpenVDB
// grid, checked against the tree header's voxel count and the root's box; from there both
// formats share one path (grid choice, class, transform, dense copy).
#include "volume/vdb.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#define NANOVDB_USE_ZIP 1  // zlib is linked anyway; NanoVDB's io reads zip-compressed grids then
#include <nanovdb/NanoVDB.h>
#include <nanovdb/util/GridChecksum.h>
#include <nanovdb/util/IO.h>
#include <nanovdb/util/NanoToOpenVDB.h>

#include "util/error.h"
#include "volume/formats.h"
#include "volume/header_io.h"

namespace vr {
namespace {

void initialize_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

std::string extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  return io::lower(path.substr(dot + 1));
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// ---- layout checks before the libraries parse anything ---------------------------------------

// Where ByteReader reads: a file itself (a .vdb: only its headers are read, each grid's tree is
// skipped by the offsets in its descriptor, so a multi-gigabyte frame costs kilobytes here) or
// bytes already in memory (a .nvdb, which NanoVDB reads whole anyway).
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) : path_(path) {
    long long size = 0;
    in_ = io::open_input(path, path, size);
    size_ = size_t(size);
  }
  size_t size() const { return size_; }
  void read(size_t at, size_t n, char* out) {
    if (at != pos_) {
      in_.clear();
      in_.seekg(std::streamoff(at));
    }
    if (!in_.read(out, std::streamsize(n))) throw InputError(path_ + ": read error");
    pos_ = at + n;
  }

 private:
  const std::string& path_;
  std::ifstream in_;
  size_t size_ = 0, pos_ = 0;
};

class MemoryBytes {
 public:
  explicit MemoryBytes(const std::string& bytes) : bytes_(bytes) {}
  size_t size() const { return bytes_.size(); }
  void read(size_t at, size_t n, char* out) const { std::memcpy(out, bytes_.data() + at, n); }

 private:
  const std::string& bytes_;
};

// Little-endian reads, each bounds-checked against the file's size (OpenVDB writes host order;
// every platform it supports is little-endian).
template <class Bytes>
class ByteReader {
 public:
  ByteReader(const std::string& path, Bytes& bytes) : path_(path), bytes_(bytes) {}
  size_t offset() const { return pos_; }
  size_t size() const { return bytes_.size(); }
  void seek(size_t at, const char* what) {
    if (at > bytes_.size()) fail(std::string(what) + " points past the end of the file (truncated?)");
    pos_ = at;
  }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    bytes_.read(pos_, sizeof(T), reinterpret_cast<char*>(&v));
    pos_ += sizeof(T);
    return v;
  }
  // n raw bytes.
  std::string bytes(size_t n, const char* what) {
    need(n, what);
    std::string s(n, '\0');
    if (n > 0) bytes_.read(pos_, n, &s[0]);
    pos_ += n;
    return s;
  }
  // OpenVDB's strings: uint32 length, then the bytes.
  std::string string(const char* what, uint32_t max_length = 1u << 20) {
    const uint32_t n = get<uint32_t>(what);
    if (n > max_length) fail(std::string(what) + " claims " + std::to_string(n) + " bytes (corrupted?)");
    return bytes(n, what);
  }
  void skip(uint64_t n, const char* what) {
    need(n, what);
    pos_ += size_t(n);
  }
  [[noreturn]] void fail(const std::string& message) const { throw InputError(path_ + ": " + message); }

 private:
  void need(uint64_t n, const char* what) const {
    if (n > bytes_.size() - pos_) fail(std::string("truncated in ") + what);
  }
  const std::string& path_;
  Bytes& bytes_;
  size_t pos_ = 0;
};

std::string read_whole_file(const std::string& path) {
  long long size = 0;
  std::ifstream in = io::open_input(path, path, size);
  std::string bytes(size_t(size), '\0');
  if (size > 0 && !in.read(&bytes[0], std::streamsize(size))) throw InputError(path + ": read error");
  return bytes;
}

constexpr int64_t kVdbMagic = 0x56444220;  // OPENVDB_MAGIC
constexpr uint32_t kMinVdbVersion = openvdb::OPENVDB_FILE_VERSION_NODE_MASK_COMPRESSION;  // 222, OpenVDB 2.0 (2013)
constexpr uint32_t kMaxMetadataItems = 1u << 16;

// A MetaMap as OpenVDB writes it: count, then per item name, type name, uint32 size and value.
void check_metamap(ByteReader<FileBytes>& r, size_t end, const char* what) {
  const uint32_t count = r.get<uint32_t>(what);
  if (count > kMaxMetadataItems) r.fail(std::string(what) + ": " + std::to_string(count) + " metadata items (corrupted?)");
  for (uint32_t i = 0; i < count; ++i) {
    const std::string name = r.string(what);
    const std::string type = r.string(what, 1024);
    const uint32_t size = r.get<uint32_t>(what);
    r.skip(size, what);
    if (r.offset() > end) r.fail(std::string(what) + ": metadata '" + io::excerpt(name) + "' runs past its grid's data");
    // Fixed-size values must have their size: OpenVDB reads sizeof(T) whatever the file says.
    static const std::map<std::string, uint32_t> fixed = {
        {"bool", 1},   {"int32", 4},  {"int64", 8},  {"float", 4},  {"double", 8}, {"vec2i", 8},
        {"vec2s", 8},  {"vec2d", 16}, {"vec3i", 12}, {"vec3s", 12}, {"vec3d", 24}, {"vec4i", 16},
        {"vec4s", 16}, {"vec4d", 32}, {"mat4s", 64}, {"mat4d", 128}};
    const auto it = fixed.find(type);
    if (it != fixed.end() && it->second != size)
      r.fail(std::string(what) + ": metadata '" + io::excerpt(name) + "' of type " + type + " has " + std::to_string(size) +
             " bytes, not " + std::to_string(it->second));
  }
}

// The map types OpenVDB's transform reader knows (math/Maps.h).
bool known_map_type(const std::string& name) {
  static const char* names[] = {"AffineMap",          "UnitaryMap",    "ScaleMap",     "UniformScaleMap",
                                "TranslationMap",     "ScaleTranslateMap", "UniformScaleTranslateMap",
                                "NonlinearFrustumMap"};
  return std::find(std::begin(names), std::end(names), name) != std::end(names);
}

// Walks a .vdb file's header, metadata and grid descriptors (io/Archive.cc, io/GridDescriptor.cc
// of OpenVDB 10) and refuses anything OpenVDB would read out of bounds or allocate absurdly for.
void check_vdb_layout(const std::string& path) {
  FileBytes bytes(path);
  ByteReader<FileBytes> r(path, bytes);
  if (bytes.size() < 8 || r.get<int64_t>("the magic number") != kVdbMagic) r.fail("not an OpenVDB file (bad magic number)");
  const uint32_t version = r.get<uint32_t>("the header");
  if (version < kMinVdbVersion || version > openvdb::OPENVDB_FILE_VERSION)
    r.fail("OpenVDB file format version " + std::to_string(version) + " is not supported (this build reads " +
           std::to_string(kMinVdbVersion) + " to " + std::to_string(openvdb::OPENVDB_FILE_VERSION) + ")");
  r.get<uint32_t>("the header");  // library major
  r.get<uint32_t>("the header");  // library minor
  if (r.get<char>("the header") == 0)
    r.fail("written as a stream without grid offsets (openvdb::io::Stream): rewrite it with openvdb::io::File");
  r.skip(36, "the header's UUID");
  check_metamap(r, bytes.size(), "the file's metadata");
  const int32_t grids = r.get<int32_t>("the grid count");
  if (grids < 0 || grids > (1 << 16)) r.fail("grid count " + std::to_string(grids) + " (corrupted?)");
  for (int32_t g = 0; g < grids; ++g) {
    const std::string name = r.string("a grid descriptor");
    std::string type = r.string("a grid descriptor", 1024);
    const std::string suffix = "_HalfFloat";  // io/GridDescriptor.cc: a float grid saved as half
    if (type.size() > suffix.size() && type.compare(type.size() - suffix.size(), suffix.size(), suffix) == 0)
      type.resize(type.size() - suffix.size());
    r.string("a grid descriptor");  // instance parent name
    if (!openvdb::GridBase::isRegistered(type))
      r.fail("grid '" + io::excerpt(name) + "' has the unknown grid type '" + io::excerpt(type) + "'");
    const int64_t grid_pos = r.get<int64_t>("a grid descriptor"), block_pos = r.get<int64_t>("a grid descriptor"),
                  end_pos = r.get<int64_t>("a grid descriptor");
    const auto size = int64_t(bytes.size());
    if (grid_pos != int64_t(r.offset()) || block_pos < grid_pos || end_pos < block_pos)
      r.fail("grid '" + io::excerpt(name) + "': inconsistent offsets in its descriptor (corrupted?)");
    if (end_pos > size)
      r.fail("grid '" + io::excerpt(name) + "' ends at byte " + std::to_string(end_pos) + " of a " + std::to_string(size) +
             "-byte file (truncated)");
    // The grid's own header: compression flags, metadata, transform.
    r.get<uint32_t>("a grid's compression flags");
    check_metamap(r, size_t(block_pos), "a grid's metadata");
    const std::string map = r.string("a grid's transform", 1024);
    if (!known_map_type(map)) r.fail("grid '" + io::excerpt(name) + "' has the unknown transform '" + io::excerpt(map) + "'");
    if (r.offset() > size_t(block_pos)) r.fail("grid '" + io::excerpt(name) + "': its header runs into its data (corrupted?)");
    r.seek(size_t(end_pos), "a grid descriptor");
  }
}

// NanoVDB: every segment header and grid record (nanovdb/util/IO.h) before NanoVDB reads them.
void check_nvdb_layout(const std::string& path, const std::string& file_bytes) {
  MemoryBytes bytes(file_bytes);
  ByteReader<MemoryBytes> r(path, bytes);
  if (bytes.size() < 8) r.fail("not a NanoVDB file (too short)");
  bool first = true;
  while (r.offset() < r.size()) {
    const auto header = r.get<nanovdb::io::Header>("a segment header");
    if (header.magic != NANOVDB_MAGIC_NUMBER) r.fail(first ? "not a NanoVDB file (bad magic number)" : "bad magic number of a segment (corrupted?)");
    first = false;
    if (header.version.getMajor() != NANOVDB_MAJOR_VERSION_NUMBER)
      r.fail("NanoVDB version " + std::to_string(header.version.getMajor()) + " files are not supported (this build reads " +
             std::to_string(NANOVDB_MAJOR_VERSION_NUMBER) + ")");
    if (header.codec != nanovdb::io::Codec::NONE && header.codec != nanovdb::io::Codec::ZIP)
      r.fail(header.codec == nanovdb::io::Codec::BLOSC ? "blosc-compressed NanoVDB grids are not supported (write them with zip or none)"
                                                       : "unknown NanoVDB codec (corrupted?)");
    if (header.gridCount == 0) r.fail("a segment with no grids (corrupted?)");
    uint64_t data = 0;
    for (uint16_t g = 0; g < header.gridCount; ++g) {
      const auto meta = r.get<nanovdb::io::MetaData>("a grid record");
      if (meta.nameSize > (1u << 20)) r.fail("a grid name of " + std::to_string(meta.nameSize) + " bytes (corrupted?)");
      // NanoVDB's reader takes the name as a C string (strlen): it must hold its terminator.
      const std::string name = r.bytes(meta.nameSize, "a grid name");
      if (name.find('\0') == std::string::npos)
        r.fail("a grid name without its terminating NUL (corrupted?)");
      if (meta.gridSize < sizeof(nanovdb::GridData) + sizeof(nanovdb::TreeData<>) || meta.gridSize > (uint64_t(1) << 40) ||
          (header.codec == nanovdb::io::Codec::NONE && meta.fileSize != meta.gridSize))
        r.fail("a grid record with inconsistent sizes (corrupted?)");
      if (meta.gridSize % NANOVDB_DATA_ALIGNMENT) r.fail("a grid size that is not a multiple of 32 bytes (corrupted?)");
      data += meta.fileSize;
      if (data > bytes.size()) r.fail("grid data past the end of the file (truncated)");
    }
    if (data > r.size() - r.offset()) r.fail("grid data past the end of the file (truncated)");
    r.skip(data, "grid data");
  }
}

// The node tables of a NanoVDB grid lie within its buffer (checked before anything follows the
// offsets), then its checksum, when it has one, covers the nodes themselves.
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

// ---- one grid, whatever the file -------------------------------------------------------------

std::string class_name(openvdb::GridClass c) { return openvdb::GridBase::gridClassToString(c); }

bool is_scalar_type(const std::string& type) {
  return type == "float" || type == "double" || type == "int32" || type == "int64" || type == "half";
}
bool is_readable_type(const std::string& type) { return type == "float" || type == "double"; }

// The listing of one OpenVDB grid, fully read (exact active count and box).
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

std::string list_names(const std::vector<VdbGridInfo>& grids, bool scalar_only) {
  std::string s;
  for (const auto& g : grids) {
    if (scalar_only && !is_scalar_type(g.type)) continue;
    s += (s.empty() ? "" : ", ") + g.name + " (" + g.type + ")";
  }
  return s.empty() ? "none" : s;
}

// Which grid to render: options.grid, else "density", else the only scalar grid. Returns its
// index, or throws InputError with the reason, naming the file.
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

// The grid's index -> world map as per-axis spacing and a translation, or InputError naming
// what it is instead.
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

// The grids of a file: OpenVDB reads .vdb itself; .nvdb grids are converted. `only` reads one
// grid (by index) instead of all; the listing covers all either way.
struct FileGrids {
  std::vector<VdbGridInfo> listing;
  openvdb::GridBase::Ptr chosen;
  size_t chosen_index = 0;
};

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

std::string box_text(const glm::ivec3& lo, const glm::ivec3& hi) {
  auto c = [](const glm::ivec3& v) { return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z); };
  return c(lo) + ".." + c(hi);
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

// Reads every grid's listing (trees included) and, when choose, also selects the grid to render.
// Each tree is read through an io::File of its own: OpenVDB checks its stream neither after a
// tree nor before the next grid, so a corrupted tree that reads past the end of the file would
// leave the stream failed under the next grid's header, whose transform name io::readString
// then sizes from a uint32 the failed read never wrote (whatever was on the stack: up to 4 GiB,
// allocated twice, for the string and for the KeyError message quoting it).
FileGrids read_vdb_file(const std::string& path, const LoadOptions& options, bool choose) {
  initialize_openvdb();
  check_vdb_layout(path);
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
    }
    return out;
  });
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

// The handle's grid as type T, or null. Not GridHandle::grid<T>(), which walks the buffer by
// the grid's own (unchecked) index and count fields.
template <class T>
const nanovdb::NanoGrid<T>* nano_grid(const nanovdb::GridHandle<nanovdb::HostBuffer>& h) {
  const auto* m = h.gridMetaData();
  if (!m || h.size() < sizeof(nanovdb::GridData) || m->gridType() != nanovdb::mapToGridType<T>()) return nullptr;
  return reinterpret_cast<const nanovdb::NanoGrid<T>*>(h.data());
}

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
    }
    return out;
  });
}

FileGrids read_any(const std::string& path, const LoadOptions& options, bool choose) {
  return extension(path) == "nvdb" ? read_nvdb_file(path, options, choose) : read_vdb_file(path, options, choose);
}

// The box to read: options.index_box if given, else the grid's active bounding box.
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

// The dense copy of a grid. `placement` gives the name and transform; `box` the index box to
// copy (read_box()); `values(fill)` returns the grid whose values fill `fill` (the region's part
// of the box, or the whole box): `placement` itself after a whole read, a clipped read otherwise.
// `active_read`, when given, receives the active voxel count of that grid (testing hook).
template <class ReadValues>
StoredGrid dense_grid(const std::string& path, const openvdb::GridBase& placement, const openvdb::CoordBBox& box,
                      const LoadOptions& options, const char* format, ReadValues&& values, uint64_t* active_read) {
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
                       uint64_t* active_read = nullptr) {
  return dense_grid(path, *g, read_box(path, *g, options), options, format, [&](const openvdb::CoordBBox&) { return g; },
                    active_read);
}

// A region read of a .vdb: the grid is chosen from the grid metadata (names, types, classes and
// the active box and count OpenVDB writes with each grid, io::Archive's grid statistics), then
// only that grid is read, clipped to the region (File::readGrid with a world box: only the tree
// nodes meeting it are read, and clipped). Returns nothing where that metadata is missing (files
// written with grid statistics off): the caller reads the whole file then.
std::optional<StoredGrid> read_vdb_region(const std::string& path, const LoadOptions& options, uint64_t* active_read) {
  initialize_openvdb();
  check_vdb_layout(path);  // the guard against OpenVDB's trust (top of file)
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

StoredGrid read_vdb_any(const std::string& path, const LoadOptions& options, uint64_t* active_read) {
  return guarded(path, [&] {
    if (options.region)
      if (auto part = read_vdb_region(path, options, active_read)) return std::move(*part);
    return dense_whole(path, read_vdb_file(path, options, true).chosen, options, "vdb", active_read);
  });
}

}  // namespace

bool is_vdb_path(const std::string& path) {
  const std::string ext = extension(path);
  return ext == "vdb" || ext == "nvdb";
}

VdbListing list_vdb_grids(const std::string& path, const LoadOptions& options) {
  VdbListing out;
  out.format = extension(path) == "nvdb" ? "nvdb" : "vdb";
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

namespace formats {

StoredGrid read_vdb(const std::string& path, const LoadOptions& options) { return read_vdb_any(path, options, nullptr); }

StoredGrid read_nvdb(const std::string& path, const LoadOptions& options) {
  return guarded(path, [&] { return dense_whole(path, read_nvdb_file(path, options, true).chosen, options, "nvdb"); });
}

}  // namespace formats

uint64_t vdb_active_voxels_read(const std::string& path, const LoadOptions& options) {
  uint64_t n = 0;
  read_vdb_any(path, options, &n);
  return n;
}

void write_vdb(const std::string& path, const Volume& volume, double tolerance) {
  if (!(tolerance >= 0) || !std::isfinite(tolerance)) throw InputError("--vdb-tolerance must be a finite number >= 0");
  initialize_openvdb();
  guarded(path, [&] {
    const glm::dvec3 s = volume.source.file_spacing, o = volume.source.file_origin;
    auto grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->setGridClass(openvdb::GRID_FOG_VOLUME);
    openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(
        openvdb::Mat4d(s.x, 0.0, 0.0, 0.0, 0.0, s.y, 0.0, 0.0, 0.0, 0.0, s.z, 0.0, o.x, o.y, o.z, 1.0));
    grid->setTransform(xf);
    auto acc = grid->getAccessor();
    const glm::ivec3 d = volume.dims;
    for (int k = 0; k < d.z; ++k)
      for (int j = 0; j < d.y; ++j)
        for (int i = 0; i < d.x; ++i) {
          const float v = volume.at(i, j, k);
          if (std::fabs(double(v)) > tolerance) acc.setValue(openvdb::Coord(i, j, k), v);
        }
    grid->pruneGrid(0.0f);  // constant leaves become tiles (exact: tolerance 0)
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    try {
      openvdb::io::File file(tmp);
      file.setCompression(openvdb::io::Archive::hasBloscCompression()
                              ? openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK
                              : openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
      file.write({grid});
      file.close();
    } catch (...) {
      std::remove(tmp.c_str());
      throw InputError(path + ": cannot write output file (is the folder there and writable?)");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      std::remove(tmp.c_str());
      throw InputError(path + ": cannot move the finished file into place");
    }
    return 0;
  });
}

}  // namespace vr
