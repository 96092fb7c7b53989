// Volume file formats: NRRD, MetaImage, VTK legacy, headerless raw, the report's .bin, content
// sniffing, the value mapping, the real files in data/, and `convert` round trips.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <unistd.h>
#include <zlib.h>

#include "run_cli.h"
#include "util/error.h"
#include "volume/load.h"
#include "temp_dir.h"

using namespace vr;
using vr::test::line_count;
using vr::test::run_volrender;

namespace {

using vr::test::TempDir;

#define DATA VOLRENDER_SOURCE_DIR "/data/"


template <class T>
std::string pack(const std::vector<T>& values, bool big_endian) {
  std::string out(values.size() * sizeof(T), '\0');
  std::memcpy(&out[0], values.data(), out.size());
  if (big_endian != !host_is_little_endian())
    swap_bytes(reinterpret_cast<unsigned char*>(&out[0]), values.size(), sizeof(T));
  return out;
}

std::string deflate_bytes(const std::string& data, bool gzip_wrapper) {
  z_stream zs{};
  REQUIRE(deflateInit2(&zs, 6, Z_DEFLATED, gzip_wrapper ? 31 : 15, 8, Z_DEFAULT_STRATEGY) == Z_OK);
  std::string out(deflateBound(&zs, uLong(data.size())) + 32, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = uInt(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(&out[0]);
  zs.avail_out = uInt(out.size());
  REQUIRE(deflate(&zs, Z_FINISH) == Z_STREAM_END);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  return out;
}

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}
std::string ramp(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s.push_back(char(i));
  return s;
}

const char* kHead = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n";

LoadOptions raw_options(std::array<long long, 3> dims, const std::string& dtype) {
  LoadOptions o;
  o.raw.dims = dims;
  o.raw.dtype = dtype;
  return o;
}

void check_same_grid(const StoredGrid& a, const StoredGrid& b) {
  CHECK(a.dims == b.dims);
  CHECK(a.dtype == b.dtype);
  CHECK(a.spacing == b.spacing);
  CHECK(a.origin == b.origin);
  CHECK(a.bytes == b.bytes);
}

}  // namespace

TEST_CASE("NRRD: attached raw data of every type in both byte orders", "[formats]") {
  const TempDir dir;
  // One NRRD spelling per type, so the aliases are exercised too.
  const std::pair<DType, const char*> types[] = {
      {DType::uint8, "unsigned char"}, {DType::int8, "signed char"},  {DType::uint16, "ushort"},
      {DType::int16, "short"},         {DType::uint32, "uint32_t"},   {DType::int32, "int"},
      {DType::float32, "float"},       {DType::float64, "double"}};
  for (const auto& [dtype, name] : types)
    for (const bool big : {false, true}) {
      INFO(name << (big ? " big" : " little"));
      visit_dtype(dtype, [&](auto tag) {
        using T = decltype(tag);
        std::vector<T> values;
        for (int i = 0; i < 8; ++i) values.push_back(T(std::is_signed_v<T> ? i * 7 - 20 : i * 9));
        const std::string path =
            dir.write("t.nrrd", std::string("NRRD0005\n# comment\ntype: ") + name + "\ndimension: 3\nsizes: 2 2 2\nendian: " +
                                    (big ? "big" : "little") + "\nencoding: raw\nkey:=value\n\n" + pack(values, big));
        const StoredGrid g = load_stored_grid(path, {});
        CHECK(g.dtype == dtype);
        CHECK(g.format == "nrrd");
        CHECK(g.dims == glm::ivec3(2));
        for (size_t i = 0; i < 8; ++i) CHECK(g.value(i) == double(values[i]));
      });
    }
}

TEST_CASE("NRRD: spacings, space directions, space origin, ascii encoding", "[formats]") {
  const TempDir dir;
  StoredGrid g = load_stored_grid(dir.write("a.nrrd", std::string(kHead) + "spacings: 0.5 1 2\nencoding: raw\n\n" + ramp(8)), {});
  CHECK(g.spacing == glm::dvec3(0.5, 1, 2));
  g = load_stored_grid(dir.write("b.nrrd", std::string(kHead) +
                                               "space: left-posterior-superior\nspace directions: (0,-1.5,0) (2,0,0) (0, 0, 3)\n"
                                               "space origin: (1,-2,3.5)\nencoding: raw\n\n" + ramp(8)),
                       {});
  CHECK(g.spacing == glm::dvec3(1.5, 2, 3));  // orientation dropped, lengths kept
  CHECK(g.origin == glm::dvec3(1, -2, 3.5));
  g = load_stored_grid(dir.write("c.nrrd", "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nencoding: ascii\n\n"
                                           "-3 -2 -1\n0 1 2\n3 4\n"),
                       {});
  CHECK(g.dtype == DType::int16);
  CHECK(g.value(0) == -3.0);
  CHECK(g.value(7) == 4.0);
}

TEST_CASE("NRRD: detached headers with one file, gzip, LIST and %d patterns", "[formats]") {
  const TempDir dir;
  const std::string data = ramp(8);
  auto expect_ramp = [](const StoredGrid& g) {
    REQUIRE(g.voxel_count() == 8);
    for (size_t i = 0; i < 8; ++i) CHECK(g.value(i) == double(i));
  };
  dir.write("sub/data.raw", "two lines\nto skip\nXYZ" + data);
  expect_ramp(load_stored_grid(dir.write("one.nhdr", std::string(kHead) +
                                                         "encoding: raw\nline skip: 2\nbyte skip: 3\ndata file: sub/data.raw\n"),
                               {}));
  dir.write("tail.raw", "any header of any length" + data);
  expect_ramp(load_stored_grid(dir.write("tail.nhdr", std::string(kHead) + "encoding: raw\nbyteskip: -1\ndatafile: tail.raw\n"), {}));
  dir.write("data.raw.gz", deflate_bytes(data, true));
  expect_ramp(load_stored_grid(dir.write("gz.nhdr", std::string(kHead) + "encoding: gzip\ndata file: data.raw.gz\n"), {}));
  // Attached gzip data.
  expect_ramp(load_stored_grid(dir.write("gz.nrrd", std::string(kHead) + "encoding: gz\n\n" + deflate_bytes(data, true)), {}));
  // Slices in numbered files, every second number.
  dir.write("slice02.raw", data.substr(0, 4));
  dir.write("slice04.raw", data.substr(4, 4));
  expect_ramp(load_stored_grid(dir.write("pattern.nhdr", std::string(kHead) + "encoding: raw\ndata file: slice%02d.raw 2 4 2\n"), {}));
  // Rows in files (subdim 1), listed.
  for (int r = 0; r < 4; ++r) dir.write("row" + std::to_string(r), data.substr(size_t(2 * r), 2));
  expect_ramp(load_stored_grid(dir.write("list.nhdr", std::string(kHead) + "encoding: raw\ndata file: LIST 1\nrow0\nrow1\nrow2\nrow3\n"), {}));
  // A detached header whose data file is absolute.
  const StoredGrid abs = load_stored_grid(
      dir.write("abs.nhdr", "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 1\nencoding: raw\ndata file: " + dir / "slice02.raw" + "\n"), {});
  CHECK(abs.voxel_count() == 4);
}

TEST_CASE("MetaImage: .mhd with a data file, .mha, byte order, compression, HeaderSize", "[formats]") {
  const TempDir dir;
  const std::vector<uint16_t> values = {0, 1, 2, 300, 4, 5, 6, 65535};
  dir.write("be.raw", "HEADER" + pack(values, true));
  StoredGrid g = load_stored_grid(
      dir.write("a.mhd", "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementSpacing = 0.5 0.5 2\nOffset = -1 2 3\n"
                         "ElementType = MET_USHORT\nBinaryDataByteOrderMSB = True\nHeaderSize = 6\nElementDataFile = be.raw\n"),
      {});
  CHECK(g.format == "metaimage");
  CHECK(g.dtype == DType::uint16);
  CHECK(g.spacing == glm::dvec3(0.5, 0.5, 2));
  CHECK(g.origin == glm::dvec3(-1, 2, 3));
  for (size_t i = 0; i < 8; ++i) CHECK(g.value(i) == values[i]);
  // .mha: zlib-compressed data after the header; ElementSize stands in for a missing spacing.
  const std::vector<float> f = {0.5f, -1, 2, 3, 4, 5, 6, 7};
  g = load_stored_grid(dir.write("b.mha", "NDims = 3\nDimSize = 2 2 2\nElementSize = 3 3 3\nElementType = MET_FLOAT\n"
                                          "CompressedData = True\nCompressedDataSize = 99\nElementDataFile = LOCAL\n" +
                                              deflate_bytes(pack(f, false), false)),
                       {});
  CHECK(g.dtype == DType::float32);
  CHECK(g.spacing == glm::dvec3(3));
  CHECK(g.value(1) == -1.0);
  // HeaderSize -1: the data are the last bytes of the file.
  dir.write("tail.raw", "junk" + ramp(8));
  g = load_stored_grid(dir.write("c.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_CHAR\nHeaderSize = -1\nElementDataFile = tail.raw\n"), {});
  CHECK(g.dtype == DType::int8);
  CHECK(g.value(7) == 7.0);
  // BinaryData = False: ASCII values.
  g = load_stored_grid(dir.write("e.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_INT\nBinaryData = False\n"
                                          "ElementDataFile = LOCAL\n-70000 1 2 3\n4 5 6 70000\n"),
                       {});
  CHECK(g.value(0) == -70000.0);
  CHECK(g.value(7) == 70000.0);
  // Slices named by a pattern.
  dir.write("s1.raw", ramp(4));
  dir.write("s2.raw", ramp(8).substr(4));
  g = load_stored_grid(dir.write("d.mhd", "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\nElementDataFile = s%d.raw 1 2 1\n"), {});
  CHECK(g.value(5) == 5.0);
}

TEST_CASE("VTK legacy: ASCII and BINARY, spacing or aspect ratio, origin, other arrays skipped", "[formats]") {
  const TempDir dir;
  // ASCII, with cell data and a vector array before the point scalars, and more after them.
  StoredGrid g = load_stored_grid(dir.write("a.vtk", "# vtk DataFile Version 2.0\ntitle\nASCII\nDATASET STRUCTURED_POINTS\n"
                                                     "DIMENSIONS 2 2 2\nASPECT_RATIO 1 2 3\nORIGIN 5 6 7\nCELL_DATA 1\n"
                                                     "SCALARS c float\nLOOKUP_TABLE default\n9\nPOINT_DATA 8\n"
                                                     "VECTORS v float\n" + repeat("0.5 ", 24) + "\nFIELD f 1\narr 2 8 int\n" + repeat("1\n", 16) +
                                                     "SCALARS density short 1\nLOOKUP_TABLE default\n-1 2 3 4\n5 6 7 8\n"
                                                     "NORMALS n float\n1 2 3\n"),
                                  {});
  CHECK(g.format == "vtk");
  CHECK(g.dtype == DType::int16);
  CHECK(g.spacing == glm::dvec3(1, 2, 3));
  CHECK(g.origin == glm::dvec3(5, 6, 7));
  CHECK(g.value(0) == -1.0);
  CHECK(g.value(7) == 8.0);
  // BINARY: big-endian, a VECTORS array first, no LOOKUP_TABLE line.
  const std::vector<float> vectors(24, 1.0f);
  const std::vector<uint16_t> scalars = {1, 2, 3, 4, 5, 6, 7, 1000};
  g = load_stored_grid(dir.write("b.vtk", "# vtk DataFile Version 3.0\ntitle\n\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\n"
                                          "SPACING 0.5 0.5 0.5\nPOINT_DATA 8\nVECTORS v float\n" + pack(vectors, true) +
                                          "\nSCALARS s unsigned_short\n" + pack(scalars, true) + "\n"),
                       {});
  CHECK(g.dtype == DType::uint16);
  CHECK(g.spacing == glm::dvec3(0.5));
  for (size_t i = 0; i < 8; ++i) CHECK(g.value(i) == scalars[i]);
}

TEST_CASE("headerless raw: --dims --dtype --endian --spacing --header-bytes", "[formats]") {
  const TempDir dir;
  const std::vector<int32_t> values = {-5, 1, 2, 3, 4, 5, 6, 70000};
  const std::string path = dir.write("v.dat", "0123456789" + pack(values, true));
  LoadOptions o = raw_options({2, 4, 1}, "int32");
  o.raw.endian = "big";
  o.raw.header_bytes = 10;
  o.raw.spacing = std::array<double, 3>{1, 2, 3};
  const StoredGrid g = load_stored_grid(path, o);
  CHECK(g.format == "raw");
  CHECK(g.dims == glm::ivec3(2, 4, 1));
  CHECK(g.spacing == glm::dvec3(1, 2, 3));
  for (size_t i = 0; i < 8; ++i) CHECK(g.value(i) == values[i]);
  // Bucky.raw needs only what its missing header would say.
  const StoredGrid b = load_stored_grid(DATA "cuda-samples/Bucky.raw", raw_options({32, 32, 32}, "uint8"));
  CHECK(b.dims == glm::ivec3(32));
}

TEST_CASE("files without a known extension are recognised by their content", "[formats]") {
  const TempDir dir;
  CHECK(load_stored_grid(dir.write("a", std::string(kHead) + "encoding: raw\n\n" + ramp(8)), {}).format == "nrrd");
  CHECK(load_stored_grid(dir.write("b.dat", "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                                            "ElementDataFile = LOCAL\n" + ramp(8)),
                         {})
            .format == "metaimage");
  CHECK(load_stored_grid(dir.write("c.legacy", "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 1 1\n"
                                               "POINT_DATA 2\nSCALARS s int\n1 2\n"),
                         {})
            .format == "vtk");
  std::ifstream bin(DATA "derived/bucky_32x32x32.a5.bin", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(bin)), std::istreambuf_iterator<char>());
  CHECK(load_stored_grid(dir.write("bucky.a5", bytes), {}).format == "bin");
}

TEST_CASE("value mapping: .bin as stored, other formats min-max, --range a clamped window", "[formats]") {
  const TempDir dir;
  const std::string nrrd = dir.write("m.nrrd", "NRRD0004\ntype: int16\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\n" +
                                                   pack(std::vector<int16_t>{-100, 0, 100, 300, 0, 0, 0, 0}, false));
  Volume v = load_volume_file(nrrd, {});
  CHECK(v.density[0] == 0.0f);
  CHECK(v.density[1] == Approx(0.25f));
  CHECK(v.density[3] == 1.0f);
  CHECK(v.source.raw_min == -100.0);
  CHECK(v.source.raw_max == 300.0);
  CHECK(v.source.mapping == "min-max [-100, 300] -> [0, 1]");
  LoadOptions o;
  o.range = std::array<double, 2>{0, 200};
  v = load_volume_file(nrrd, o);
  CHECK(v.density[0] == 0.0f);  // clamped
  CHECK(v.density[2] == 0.5f);
  CHECK(v.density[3] == 1.0f);  // clamped
  CHECK(v.source.mapping == "window [0, 200] -> [0, 1], clamped");
  CHECK(v.source.raw_max == 300.0);  // the raw range stays the raw range
  o.range = std::array<double, 2>{5, 5};
  CHECK_THROWS_AS(load_volume_file(nrrd, o), InputError);
  // The report's .bin: densities as stored, unless a window is given.
  const std::string bin = DATA "derived/carotid_76x49x45.a5.bin";
  const StoredGrid g = load_stored_grid(bin, {});
  v = load_volume_file(bin, {});
  CHECK(v.source.mapping == "as stored");
  for (size_t i = 0; i < g.voxel_count(); i += 997) CHECK(double(v.density[i]) == g.value(i));
  o.range = std::array<double, 2>{0, 0.5};
  v = load_volume_file(bin, o);
  CHECK(value_range(v.density) == glm::vec2(0, 1));
  // A constant volume maps to 0.
  v = load_volume_file(dir.write("c.nrrd", std::string(kHead) + "encoding: raw\n\n" + std::string(8, '\7')), {});
  CHECK(value_range(v.density) == glm::vec2(0));
  CHECK(v.source.mapping == "min-max: constant value 7 -> 0");
}

TEST_CASE("the real files in data/ load with their dims, spacing and value range", "[formats][data]") {
  struct Expected {
    const char* file;
    LoadOptions options;
    glm::ivec3 dims;
    glm::dvec3 spacing, origin;
    DType dtype;
    double lo, hi;
  };
  const Expected files[] = {
      {"cuda-samples/Bucky.raw", raw_options({32, 32, 32}, "uint8"), {32, 32, 32}, {1, 1, 1}, {0, 0, 0}, DType::uint8, 0, 255},
      {"vtk-data/ironProt.vtk", {}, {68, 68, 68}, {1, 1, 1}, {0, 0, 0}, DType::uint8, 0, 255},
      {"vtk-data/carotid.vtk", {}, {76, 49, 45}, {1, 1, 1}, {100, 80, 1}, DType::float32, 0, 580},
      {"vtk-data/HeadMRVolume.mhd", {}, {48, 62, 42}, {4, 4, 4}, {0, 0, 0}, DType::uint8, 0, 255},
      {"derived/bucky_32x32x32.a5.bin", {}, {32, 32, 32}, glm::dvec3(1.0 / 31), {0, 0, 0}, DType::float32, 0, 1},
      {"derived/ironProt_68x68x68.a5.bin", {}, {68, 68, 68}, glm::dvec3(1.0 / 67), {0, 0, 0}, DType::float32, 0, 1},
      {"derived/carotid_76x49x45.a5.bin", {}, {76, 49, 45}, glm::dvec3(1.0 / 75), {0, 0, 0}, DType::float32, 0, 1},
  };
  for (const auto& e : files) {
    INFO(e.file);
    const Volume v = load_volume_file(std::string(DATA) + e.file, e.options);
    CHECK(v.dims == e.dims);
    for (int a = 0; a < 3; ++a) {
      CHECK(v.source.file_spacing[a] == Approx(e.spacing[a]));
      CHECK(v.source.file_origin[a] == e.origin[a]);
    }
    CHECK(v.source.dtype == dtype_name(e.dtype));
    CHECK(v.source.raw_min == Approx(e.lo).margin(1e-6));
    CHECK(v.source.raw_max == Approx(e.hi));
    CHECK(value_range(v.density) == glm::vec2(0, 1));
    CHECK(v.box_size()[0] <= 1.0f + 1e-6f);
  }
  // The derived .bin files hold the same densities as the originals mapped by min-max.
  const std::pair<const char*, const char*> pairs[] = {{"vtk-data/ironProt.vtk", "derived/ironProt_68x68x68.a5.bin"},
                                                       {"vtk-data/carotid.vtk", "derived/carotid_76x49x45.a5.bin"}};
  for (const auto& [original, derived] : pairs) {
    const Volume a = load_volume_file(std::string(DATA) + original, {}), b = load_volume_file(std::string(DATA) + derived, {});
    REQUIRE(a.density.size() == b.density.size());
    float worst = 0;
    for (size_t i = 0; i < a.density.size(); ++i) worst = std::max(worst, std::fabs(a.density[i] - b.density[i]));
    CHECK(worst < 1e-6f);
  }
}

TEST_CASE("the real files in data/ load from the command line with no format flags but raw's", "[formats][data][cli]") {
  const std::pair<const char*, const char*> files[] = {
      {"cuda-samples/Bucky.raw", "--dims 32,32,32 --dtype uint8"}, {"vtk-data/ironProt.vtk", ""},
      {"vtk-data/carotid.vtk", ""}, {"vtk-data/HeadMRVolume.mhd", ""}, {"derived/bucky_32x32x32.a5.bin", ""}};
  for (const auto& [file, flags] : files) {
    INFO(file);
    const auto r = run_volrender(std::string("info --backend reference --volume '") + DATA + file + "' " + flags);
    CHECK(r.exit_code == 0);
    CHECK(r.err.empty());
  }
  const auto r = run_volrender("info --backend reference --volume '" DATA "vtk-data/carotid.vtk'");
  for (const char* key : {"format: vtk\n", "dtype: float32\n", "dims: 76 49 45\n", "origin: 100 80 1\n", "range: 0 580\n",
                          "mapping: min-max [0, 580] -> [0, 1]\n", "density_range: 0 1\n"})
    CHECK(r.out.find(key) != std::string::npos);
  const auto w = run_volrender("info --backend reference --range 100,200 --volume '" DATA "vtk-data/carotid.vtk'");
  CHECK(w.out.find("range: 0 580\n") != std::string::npos);
  CHECK(w.out.find("mapping: window [100, 200] -> [0, 1], clamped\n") != std::string::npos);
}

TEST_CASE("convert: NRRD round trips keep dims, spacing, origin, type and values exactly", "[formats][cli]") {
  const TempDir dir;
  // An anisotropic signed volume with an origin, next to the real files.
  const std::string own = dir.write("own.nrrd", "NRRD0004\ntype: int16\ndimension: 3\nsizes: 3 2 2\nendian: big\nencoding: raw\n"
                                                "spacings: 0.1 0.25 3.3333333333333335\naxis mins: -7.5 1e-3 42\n\n" +
                                                    pack(std::vector<int16_t>{-32768, -1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 32767}, true));
  const std::pair<std::string, std::string> inputs[] = {
      {DATA "cuda-samples/Bucky.raw", "--dims 32,32,32 --dtype uint8"}, {DATA "vtk-data/carotid.vtk", ""},
      {DATA "vtk-data/HeadMRVolume.mhd", ""}, {DATA "derived/bucky_32x32x32.a5.bin", ""}, {own, ""}};
  for (const auto& [in, flags] : inputs) {
    LoadOptions o;
    if (!flags.empty()) o = raw_options({32, 32, 32}, "uint8");
    const StoredGrid original = load_stored_grid(in, o);
    for (const char* out : {"x.nrrd", "x.nhdr", "gz.nrrd", "gz.nhdr"}) {
      INFO(in << " -> " << out);
      const bool gz = out[0] == 'g';
      const auto r = run_volrender("convert '" + in + "' " + dir / out + " " + flags + (gz ? " --encoding gzip" : ""));
      REQUIRE(r.exit_code == 0);
      CHECK(line_count(r.out) == 1);
      const StoredGrid copy = load_stored_grid(dir / out, {});
      check_same_grid(copy, original);
      // The stored type is kept, so a second trip gives identical bytes.
      const auto again = run_volrender("convert " + dir / out + " " + dir / "again.nrrd");
      REQUIRE(again.exit_code == 0);
      check_same_grid(load_stored_grid(dir / "again.nrrd", {}), original);
    }
  }
  CHECK(std::filesystem::exists(dir / "gz.raw.gz"));
  CHECK(std::filesystem::exists(dir / "x.raw"));
}

TEST_CASE("convert: .bin holds the densities as rendered; anisotropic input is refused", "[formats][cli]") {
  const TempDir dir;
  auto r = run_volrender("convert '" DATA "vtk-data/carotid.vtk' " + dir / "c.bin");
  REQUIRE(r.exit_code == 0);
  const Volume source = load_volume_file(DATA "vtk-data/carotid.vtk", {}), bin = load_volume_file(dir / "c.bin", {});
  CHECK(bin.dims == source.dims);
  CHECK(bin.density == source.density);
  CHECK(bin.source.file_spacing.x == Approx(1.0));
  // A window is applied before writing.
  r = run_volrender("convert '" DATA "vtk-data/carotid.vtk' " + dir / "w.bin --range 0,290");
  REQUIRE(r.exit_code == 0);
  const Volume windowed = load_volume_file(dir / "w.bin", {});
  CHECK(windowed.density[size_t(std::max_element(source.density.begin(), source.density.end()) - source.density.begin())] == 1.0f);
  // One spacing only: anisotropic input fails with one line and writes nothing.
  dir.write("aniso.nrrd", std::string(kHead) + "spacings: 1 1 2\nencoding: raw\n\n" + ramp(8));
  r = run_volrender("convert " + dir / "aniso.nrrd " + dir / "aniso.bin");
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(r.err.find("anisotropic") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "aniso.bin"));
  // Usage errors of convert.
  for (const std::string& args : {"convert " + dir / "aniso.nrrd " + dir / "x.png", "convert " + dir / "aniso.nrrd " + dir / "x.nrrd --range 0,1",
                                 "convert " + dir / "aniso.nrrd " + dir / "x.bin --encoding gzip",
                                 "convert " + dir / "aniso.nrrd " + dir / "x.nrrd --encoding lz4", "convert " + dir / "aniso.nrrd"}) {
    INFO(args);
    r = run_volrender(args);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
  }
  CHECK(std::distance(std::filesystem::directory_iterator(dir.path), std::filesystem::directory_iterator()) == 3);  // no temporary files left
}
