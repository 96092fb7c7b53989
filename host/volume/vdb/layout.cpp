// The layout checks (layout.h). OpenVDB 10.0.1 trusts the lengths and offsets in a file's header:
// a corrupted string length makes it allocate gigabytes, a bad grid offset makes it seek
// anywhere. So before OpenVDB sees a file, check_vdb_layout() walks the header, the file's
// metadata, every grid descriptor and each grid's own metadata and transform name with our own
// bounds checks; NanoVDB files get the same (check_nvdb_layout(), then each grid's node tables
// and its checksum, check_nano_grid() in nanovdb_read.cpp).
#include "volume/vdb/layout.h"

#include <algorithm>
#include <map>

// version.h, not openvdb.h: the file format's constants without the grid and tree headers
// (the build of this file stays light; the grid types come in through check_vdb_layout()'s caller).
#include <openvdb/version.h>

#include <nanovdb/util/IO.h>

#include "util/error.h"
#include "volume/header_io.h"
#include "volume/vdb/bytes.h"

namespace vr::vdb {
namespace {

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
}  // namespace

void check_vdb_layout(const std::string& path, GridTypeKnown type_known) {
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
    if (!type_known(type))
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


}  // namespace vr::vdb
