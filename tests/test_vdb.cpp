// OpenVDB and NanoVDB input and .vdb output, on files the tests write themselves with OpenVDB:
// a fog sphere (a level set converted to fog), several grids, a float grid saved as half, a
// translated and anisotropically scaled grid, rotated and frustum transforms, a NanoVDB file,
// malformed files, `convert` round trips and VDB time series in the union box.
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/math/Maps.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include "run_cli.h"
#include "util/error.h"
#include "volume/load.h"
#include "volume/vdb.h"
#include "temp_dir.h"

using namespace vr;
using vr::test::read_text;
using vr::test::run_volrender;

namespace {

using vr::test::TempDir;


void write_grids(const std::string& path, const openvdb::GridPtrVec& grids, uint32_t compression = openvdb::io::COMPRESS_ZIP) {
  openvdb::initialize();
  openvdb::io::File file(path);
  file.setCompression(compression);
  file.write(grids);
  file.close();
}

// A float fog grid with value f(i,j,k) active on [lo, hi] (inclusive).
template <class GridT, class F>
typename GridT::Ptr make_grid(const std::string& name, openvdb::Coord lo, openvdb::Coord hi, F f) {
  auto g = GridT::create(0);
  g->setName(name);
  g->setGridClass(openvdb::GRID_FOG_VOLUME);
  auto acc = g->getAccessor();
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) acc.setValue(openvdb::Coord(x, y, z), typename GridT::ValueType(f(x, y, z)));
  return g;
}

openvdb::math::Transform::Ptr scale_translate(double sx, double sy, double sz, double tx, double ty, double tz) {
  openvdb::Mat4d m = openvdb::Mat4d::identity();
  m(0, 0) = sx, m(1, 1) = sy, m(2, 2) = sz;
  m.setTranslation(openvdb::Vec3d(tx, ty, tz));
  return openvdb::math::Transform::createLinearTransform(m);
}

float bump(int x, int y, int z) { return 0.25f + 0.01f * float(x) + 0.02f * float(y) + 0.03f * float(z); }

std::string load_error(const std::string& path, LoadOptions o = {}) {
  try {
    load_stored_grid(path, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

void write_bytes(const std::string& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }

}  // namespace

TEST_CASE("a fog sphere made from a level set reads as its voxels, the background outside them", "[vdb]") {
  openvdb::initialize();
  TempDir dir;
  auto sdf = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(5.0f, openvdb::Vec3f(0.0f), 1.0f, 3.0f);
  sdf->setName("surface");
  write_grids(dir / "sdf.vdb", {sdf});
  // The level set itself is refused, saying how to get a fog volume.
  const std::string err = load_error(dir / "sdf.vdb");
  CHECK(err.find("level set") != std::string::npos);
  CHECK(err.find("fog volume") != std::string::npos);

  auto fog = sdf->deepCopy();
  openvdb::tools::sdfToFogVolume(*fog);
  fog->setName("density");
  write_grids(dir / "fog.vdb", {fog}, openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
  const StoredGrid g = load_stored_grid(dir / "fog.vdb", {});
  const openvdb::CoordBBox box = fog->evalActiveVoxelBoundingBox();
  REQUIRE(g.format == "vdb");
  REQUIRE(g.dtype == DType::float32);
  REQUIRE(g.dims == glm::ivec3(box.dim().x(), box.dim().y(), box.dim().z()));
  CHECK(g.values_are_densities);
  CHECK(g.origin == glm::dvec3(box.min().x(), box.min().y(), box.min().z()));  // voxel size 1, no translation
  auto acc = fog->getConstAccessor();
  size_t mismatches = 0, inside = 0;
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        const openvdb::Coord c = box.min() + openvdb::Coord(i, j, k);
        const float expect = acc.isValueOn(c) ? acc.getValue(c) : fog->background();
        const float got = g.get<float>(size_t(i) + size_t(g.dims.x) * (size_t(j) + size_t(g.dims.y) * size_t(k)));
        mismatches += got != expect;
        inside += got == 1.0f;
      }
  CHECK(mismatches == 0);
  CHECK(inside > 0);  // the interior: fog 1
  // Active tiles count as active voxels: one 8^3 tile beside a single voxel.
  auto tiled = openvdb::FloatGrid::create(0.0f);
  tiled->setName("density");
  tiled->tree().addTile(1, openvdb::Coord(8, 0, 0), 0.75f, true);
  tiled->tree().setValue(openvdb::Coord(0, 0, 0), 0.5f);
  write_grids(dir / "tile.vdb", {tiled});
  const StoredGrid t = load_stored_grid(dir / "tile.vdb", {});
  REQUIRE(t.dims == glm::ivec3(16, 8, 8));
  size_t wrong = 0;
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 16; ++i)
        wrong += t.get<float>(size_t(i + 16 * (j + 8 * k))) != (i >= 8 ? 0.75f : i + j + k == 0 ? 0.5f : 0.0f);
  CHECK(wrong == 0);
  // Rendering it works and is not empty (reference backend, a tiny image).
  const auto r = run_volrender("render --backend reference --volume " + dir / "fog.vdb" + " --width 16 --height 16 --out " + dir / "fog.pfm");
  CHECK(r.exit_code == 0);
}

TEST_CASE("VDB grid choice: density by default, --grid, vector grids and ambiguity refused by name", "[vdb]") {
  TempDir dir;
  const openvdb::Coord lo(0, 0, 0), hi(3, 2, 1);
  auto density = make_grid<openvdb::FloatGrid>("density", lo, hi, bump);
  auto heat = make_grid<openvdb::DoubleGrid>("heat", lo, hi, [](int x, int, int) { return 1.0 / 3.0 + x; });
  auto vel = openvdb::Vec3SGrid::create();
  vel->setName("vel");
  vel->tree().setValue(openvdb::Coord(1, 1, 1), openvdb::Vec3s(1, 2, 3));
  write_grids(dir / "sim.vdb", {density, heat, vel});

  const StoredGrid d = load_stored_grid(dir / "sim.vdb", {});
  CHECK(d.dtype == DType::float32);
  CHECK(d.dims == glm::ivec3(4, 3, 2));
  CHECK(d.get<float>(1 + 4 * (2 + 3 * 1)) == bump(1, 2, 1));
  // Values as stored; --range maps them like any format's.
  const Volume as_stored = load_volume_file(dir / "sim.vdb", {});
  CHECK(as_stored.source.mapping == "as stored");
  CHECK(as_stored.density[5] == bump(1, 1, 0));
  LoadOptions windowed;
  windowed.range = std::array<double, 2>{0.0, 2.0};
  const Volume mapped = load_volume_file(dir / "sim.vdb", windowed);
  CHECK(mapped.density[5] == float(double(bump(1, 1, 0)) / 2.0));
  LoadOptions o;
  o.grid = "heat";
  const StoredGrid h = load_stored_grid(dir / "sim.vdb", o);
  CHECK(h.dtype == DType::float64);
  CHECK(h.get<double>(3) == 1.0 / 3.0 + 3);  // doubles kept exactly
  o.grid = "vel";
  CHECK(load_error(dir / "sim.vdb", o).find("'vel' is a vector grid (vec3s)") != std::string::npos);
  o.grid = "nope";
  CHECK(load_error(dir / "sim.vdb", o).find("no grid named 'nope' (grids: density (float), heat (double), vel (vec3s))") != std::string::npos);

  auto temperature = make_grid<openvdb::FloatGrid>("temperature", lo, hi, bump);
  write_grids(dir / "two.vdb", {heat, temperature, vel});
  CHECK(load_error(dir / "two.vdb").find("several scalar grids and none named 'density': heat (double), temperature (float); pick one with --grid NAME") !=
        std::string::npos);
  write_grids(dir / "one.vdb", {vel, temperature});
  CHECK(load_stored_grid(dir / "one.vdb", {}).dims == glm::ivec3(4, 3, 2));  // the only scalar grid
  write_grids(dir / "vec.vdb", {vel});
  CHECK(load_error(dir / "vec.vdb").find("no scalar grid to render (grids: vel (vec3s))") != std::string::npos);

  // info lists every grid and marks the rendered one; the CLI takes --grid.
  auto r = run_volrender("info --backend reference --volume " + dir / "sim.vdb");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("grids: 3\n") != std::string::npos);
  CHECK(r.out.find("grid 0: name=density type=float class=\"fog volume\" active_voxels=24 active_box=0,0,0..3,2,1 "
                   "voxel_size=1,1,1 transform=UniformScaleMap (rendered)\n") != std::string::npos);
  CHECK(r.out.find("grid 2: name=vel type=vec3s class=\"unknown\" active_voxels=1 active_box=1,1,1..1,1,1") != std::string::npos);
  CHECK(r.out.find("rendered_grid: density\n") != std::string::npos);
  CHECK(r.out.find("dims: 4 3 2\n") != std::string::npos);
  r = run_volrender("info --backend reference --volume " + dir / "sim.vdb" + " --grid heat");
  CHECK(r.out.find("rendered_grid: heat\n") != std::string::npos);
  CHECK(r.out.find("dtype: float64\n") != std::string::npos);
  r = run_volrender("info --backend reference --volume " + dir / "two.vdb");
  CHECK(r.exit_code == 2);
  CHECK(r.out.find("rendered_grid: none: several scalar grids") != std::string::npos);
  CHECK(vr::test::line_count(r.err) == 1);
  // --grid on a file that is not VDB is an error, not ignored.
  r = run_volrender("info --backend reference --volume " VOLRENDER_SOURCE_DIR "/data/derived/bucky_32x32x32.a5.bin --grid x");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--grid and --vdb-box apply only to OpenVDB") != std::string::npos);
}

TEST_CASE("a float grid saved as half reads as the half values", "[vdb]") {
  TempDir dir;
  auto g = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(0), openvdb::Coord(7, 7, 7),
                                         [](int x, int y, int z) { return 0.1f + 0.001f * float(x + 8 * y + 64 * z); });
  g->setSaveFloatAsHalf(true);
  write_grids(dir / "half.vdb", {g});
  const StoredGrid s = load_stored_grid(dir / "half.vdb", {});
  REQUIRE(s.dims == glm::ivec3(8));
  size_t rounded = 0, wrong = 0;
  for (size_t i = 0; i < s.voxel_count(); ++i) {
    const float full = 0.1f + 0.001f * float(i);
    const float half = float(openvdb::math::half(full));
    wrong += s.get<float>(i) != half;
    rounded += half != full;
  }
  CHECK(wrong == 0);
  CHECK(rounded > 400);  // the file really held halves
  const auto r = run_volrender("info --backend reference --volume " + dir / "half.vdb");
  CHECK(r.out.find("type=float (saved as half)") != std::string::npos);
}

TEST_CASE("a VDB transform gives spacing and origin; rotation, shear, mirror and frustum are refused by name", "[vdb]") {
  TempDir dir;
  auto g = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(2, 3, 4), openvdb::Coord(5, 5, 5), bump);
  g->setTransform(scale_translate(0.5, 1.0, 2.0, 10.0, -3.0, 4.0));
  // An inactive voxel with a value of its own inside the box reads as the background.
  g->tree().setValueOff(openvdb::Coord(3, 4, 5), 7.0f);
  write_grids(dir / "placed.vdb", {g});
  const StoredGrid s = load_stored_grid(dir / "placed.vdb", {});
  CHECK(s.dims == glm::ivec3(4, 3, 2));
  CHECK(s.spacing == glm::dvec3(0.5, 1.0, 2.0));
  CHECK(s.origin == glm::dvec3(10.0 + 2 * 0.5, -3.0 + 3 * 1.0, 4.0 + 4 * 2.0));
  CHECK(s.get<float>(0) == bump(2, 3, 4));
  CHECK(s.get<float>(1 + 4 * (1 + 3 * 1)) == 0.0f);  // (3,4,5): inactive
  // --vdb-box reads another box: outside the active voxels, the background.
  LoadOptions o;
  o.index_box = std::array<int, 6>{0, 0, 0, 5, 5, 5};
  const StoredGrid b = load_stored_grid(dir / "placed.vdb", o);
  CHECK(b.dims == glm::ivec3(6));
  CHECK(b.origin == glm::dvec3(10.0, -3.0, 4.0));
  CHECK(b.get<float>(0) == 0.0f);
  CHECK(b.get<float>(2 + 6 * (3 + 6 * 4)) == bump(2, 3, 4));

  struct Case {
    std::string name, expect;
    openvdb::math::Transform::Ptr transform;
  };
  openvdb::math::Mat4d rot = openvdb::math::Mat4d::identity();
  rot.setToRotation(openvdb::math::Z_AXIS, 0.3);
  openvdb::math::Mat4d shear = openvdb::math::Mat4d::identity();
  shear(1, 0) = 0.25;
  const Case cases[] = {
      {"rotated", "rotated or sheared transform", openvdb::math::Transform::createLinearTransform(rot)},
      {"sheared", "rotated or sheared transform", openvdb::math::Transform::createLinearTransform(shear)},
      {"mirrored", "mirrored",
       scale_translate(-1.0, 1.0, 1.0, 0.0, 0.0, 0.0)},
      {"frustum", "frustum transform",
       openvdb::math::Transform::createFrustumTransform(openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(7)), 0.5, 1.0, 1.0)},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    auto t = g->deepCopy();
    t->setTransform(c.transform);
    write_grids(dir / (c.name + ".vdb"), {t});
    CHECK(load_error(dir / (c.name + ".vdb")).find(c.expect) != std::string::npos);
  }
  const auto r = run_volrender("info --backend reference --volume " + dir / "rotated.vdb");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("rotated or sheared transform (AffineMap)") != std::string::npos);
}

TEST_CASE("a NanoVDB file reads like the OpenVDB grid it came from; a corrupted one is refused", "[vdb]") {
  TempDir dir;
  auto g = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(-3, 0, 2), openvdb::Coord(4, 9, 6), bump);
  g->setTransform(scale_translate(0.5, 0.25, 2.0, 1.0, 2.0, 3.0));
  write_grids(dir / "g.vdb", {g});
  auto handle = nanovdb::openToNanoVDB(*g);
  nanovdb::io::writeGrid(dir / "g.nvdb", handle);
  const StoredGrid a = load_stored_grid(dir / "g.vdb", {}), b = load_stored_grid(dir / "g.nvdb", {});
  CHECK(b.format == "nvdb");
  CHECK(a.dims == b.dims);
  CHECK(a.spacing == b.spacing);
  CHECK(a.origin == b.origin);
  CHECK(a.bytes == b.bytes);
  auto r = run_volrender("info --backend reference --volume " + dir / "g.nvdb");
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("grid 0: name=density type=float class=\"fog volume\" active_voxels=400 active_box=-3,0,2..4,9,6 "
                   "voxel_size=0.5,0.25,2") != std::string::npos);
  // convert .nvdb to NRRD: dense over the active box.
  r = run_volrender("convert " + dir / "g.nvdb" + " " + dir / "g.nrrd");
  REQUIRE(r.exit_code == 0);
  CHECK(load_stored_grid(dir / "g.nrrd", {}).bytes == a.bytes);

  // One flipped byte in a leaf's values: a full checksum catches it (NanoVDB's default, partial,
  // covers the header and root only).
  nanovdb::io::writeGrid(dir / "full.nvdb", nanovdb::openToNanoVDB(*g, nanovdb::StatsMode::Default, nanovdb::ChecksumMode::Full));
  CHECK(load_stored_grid(dir / "full.nvdb", {}).bytes == a.bytes);
  std::string bytes = read_text(dir / "full.nvdb");
  bytes[bytes.size() - 100] = char(bytes[bytes.size() - 100] ^ 0x40);
  write_bytes(dir / "bad.nvdb", bytes);
  const std::string nerr = load_error(dir / "bad.nvdb");
  INFO(nerr);
  CHECK(nerr.find("checksum") != std::string::npos);
}

TEST_CASE("malformed, truncated and corrupted VDB files are refused with one line naming the file", "[vdb]") {
  TempDir dir;
  auto density = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(0), openvdb::Coord(9, 9, 9), bump);
  auto heat = make_grid<openvdb::DoubleGrid>("heat", openvdb::Coord(0), openvdb::Coord(3), bump);
  write_grids(dir / "good.vdb", {density, heat});
  auto handle = nanovdb::openToNanoVDB(*density);
  nanovdb::io::writeGrid(dir / "good.nvdb", handle);
  for (const std::string ext : {"vdb", "nvdb"}) {
    const std::string good = read_text(dir / ("good." + ext));
    const std::string path = dir / ("bad." + ext);
    // Every truncation (in steps), then bytes flipped all over the header and the data: each
    // must read or fail with an InputError naming the file, never crash.
    // Whole reads and region reads (the .vdb one clipped, from the grid metadata).
    LoadOptions region;
    region.region = [](glm::ivec3 d, glm::dvec3) { return VoxelBox{glm::ivec3(0), glm::max(d / 2, glm::ivec3(0))}; };
    for (const LoadOptions& o : {LoadOptions{}, region}) {
      size_t refused = 0, tried = 0;
      for (size_t n = 0; n < good.size(); n += 1 + n / 16) {
        write_bytes(path, good.substr(0, n));
        const std::string err = load_error(path, o);
        ++tried;
        refused += err.rfind(path + ": ", 0) == 0;
      }
      CHECK(refused == tried);  // no prefix of the file is a file
      for (size_t at = 0; at < good.size(); at += 1 + at / 8) {
        std::string bytes = good;
        bytes[at] = char(bytes[at] ^ 0xA5);
        write_bytes(path, bytes);
        const std::string err = load_error(path, o);
        INFO(ext << " byte " << at << (o.region ? " (region)" : "") << ": " << err);
        CHECK((err.empty() || err.rfind(path + ": ", 0) == 0));
      }
    }
  }
  write_bytes(dir / "empty.vdb", "");
  CHECK(load_error(dir / "empty.vdb").find("not an OpenVDB file") != std::string::npos);
  std::string bytes = read_text(dir / "good.vdb");
  write_bytes(dir / "cut.vdb", bytes.substr(0, bytes.size() / 2));
  const auto r = run_volrender("render --backend reference --volume " + dir / "cut.vdb" + " --out " + dir / "cut.png");
  CHECK(r.exit_code == 2);
  CHECK(vr::test::line_count(r.err) == 1);
  CHECK(r.err.find(dir / "cut.vdb") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "cut.png"));
}

TEST_CASE("a VDB tree that disagrees with what its file says of it is refused before its dense copy", "[vdb]") {
  TempDir dir;
  auto density = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(0), openvdb::Coord(9, 9, 9), bump);
  auto heat = make_grid<openvdb::DoubleGrid>("heat", openvdb::Coord(0), openvdb::Coord(3), bump);
  write_grids(dir / "good.vdb", {density, heat});
  const std::string good = read_text(dir / "good.vdb"), path = dir / "bad.vdb";
  REQUIRE(load_error(dir / "good.vdb").empty());
  const std::string refused = path + ": grid 'density': its tree (";
  {
    // The grid statistics OpenVDB writes with each grid (file_bbox_max: uint32 name length,
    // name, uint32 type length, "vec3i", uint32 size 12, x y z) say 8 where the tree reaches 9.
    std::string bytes = good;
    const size_t x = bytes.find("file_bbox_max") + 13 + 4 + 5 + 4;
    REQUIRE(bytes.at(x) == 9);
    bytes[x] = 8;
    write_bytes(path, bytes);
    CHECK(load_error(path) == refused + "1000 active voxels in 0,0,0..9,9,9) disagrees with the grid statistics stored with it "
                                        "(1000 active voxels in 0,0,0..8,9,9): corrupted");
  }
  {
    // Bits flipped in the child mask of density's top internal node (after its tree's buffer
    // count 1, background 0, 0 tiles, 1 child at 0,0,0, the mask starts with that child's bit):
    // OpenVDB reads nodes that are not there, past the end of the file, and then 'heat' from
    // its failed stream. Each grid has a stream of its own, so this is the tree disagreeing
    // with its statistics, not a KeyError quoting a transform name of uninitialized length.
    std::string bytes = good;
    const std::string root("\1\0\0\0" "\0\0\0\0" "\0\0\0\0" "\1\0\0\0" "\0\0\0\0\0\0\0\0\0\0\0\0" "\1", 29);
    const size_t mask = bytes.find(root, bytes.find("UniformScaleMap"));
    REQUIRE(mask != std::string::npos);
    bytes[mask + 28 + 975] = char(bytes[mask + 28 + 975] ^ 0xA5);
    write_bytes(path, bytes);
    const std::string err = load_error(path);
    INFO(err.substr(0, 300));
    CHECK(err.rfind(refused, 0) == 0);
    CHECK(err.find("disagrees with the grid statistics stored with it (1000 active voxels in 0,0,0..9,9,9): corrupted") != std::string::npos);
  }
  {
    // NanoVDB: one more active voxel in the last leaf's value mask (its byte 63 is x=7, y=7 of
    // the leaf at 8,8,8, all inactive), where NanoVDB's default checksum does not reach: the
    // nodes disagree with the tree header's voxel count and the root's box.
    auto handle = nanovdb::openToNanoVDB(*density);
    const auto* grid = handle.grid<float>();
    REQUIRE(grid != nullptr);
    const auto* leaf = grid->tree().getFirstLeaf() + (grid->tree().nodeCount(0) - 1);
    REQUIRE(leaf->origin() == nanovdb::Coord(8, 8, 8));
    const size_t mask_at = size_t(reinterpret_cast<const char*>(&leaf->valueMask()) - reinterpret_cast<const char*>(grid));
    nanovdb::io::writeGrid(dir / "good.nvdb", handle);
    std::string bytes = read_text(dir / "good.nvdb");
    REQUIRE(bytes.size() > grid->gridSize());
    const size_t at = bytes.size() - grid->gridSize() + mask_at + 63;  // the grid's buffer ends the file
    REQUIRE(bytes.at(at) == 0);
    bytes[at] = char(0x80);
    write_bytes(dir / "bad.nvdb", bytes);
    CHECK(load_error(dir / "bad.nvdb") == dir / "bad.nvdb" + ": grid 'density': its tree (1001 active voxels in 0,0,0..15,15,15) "
                                                          "disagrees with its NanoVDB tree and root headers (1000 active voxels in 0,0,0..9,9,9): corrupted");
  }
}

TEST_CASE("a VDB region read reads the chosen grid clipped to the region, with or without grid statistics", "[vdb][bricks]") {
  TempDir dir;
  // A scaled, translated double grid: two blocks 300 voxels apart, one a tile (a constant 8^3
  // leaf pruned), beside a float grid of another name.
  auto density = make_grid<openvdb::DoubleGrid>("density", openvdb::Coord(-3, 2, 0), openvdb::Coord(12, 9, 5), bump);
  density->tree().addTile(1, openvdb::Coord(296, 0, 0), 0.75, true);
  density->setTransform(scale_translate(0.5, 1.0, 2.0, -1.0, 3.0, 0.25));
  auto other = make_grid<openvdb::FloatGrid>("other", openvdb::Coord(0), openvdb::Coord(300, 2, 2), bump);
  const std::string with = dir / "with.vdb", without = dir / "without.vdb";
  write_grids(with, {density, other});
  {
    openvdb::io::File file(without);
    file.setGridStatsMetadataEnabled(false);  // no file_bbox_min/max, file_voxel_count
    file.write({density, other});
    file.close();
  }
  const LoadOptions plain;
  const StoredGrid whole = load_stored_grid(with, plain);
  REQUIRE(whole.dims == glm::ivec3(303 - -3 + 1, 9 - 0 + 1, 7 - 0 + 1));
  // Regions in the index box (from -3, 0, 0): part of the near block (768 active voxels), the
  // tile's edge (512), both; each with the most active voxels its clipped read may hold.
  const uint64_t near_block = 16 * 8 * 6, tile = 512;
  REQUIRE(density->activeVoxelCount() == near_block + tile);
  const std::pair<VoxelBox, uint64_t> cases[] = {{VoxelBox{glm::ivec3(1, 3, 1), glm::ivec3(10, 9, 4)}, near_block},
                                                 {VoxelBox{glm::ivec3(295, 0, 0), glm::ivec3(306, 9, 7)}, tile},
                                                 {VoxelBox{glm::ivec3(0, 0, 0), glm::ivec3(306, 5, 3)}, near_block + tile}};
  for (const auto& [r, most] : cases) {
    CAPTURE(r.lo.x, r.hi.x);
    LoadOptions o;
    o.region = [&](glm::ivec3 d, glm::dvec3) {
      CHECK(d == whole.dims);
      return r;
    };
    const StoredGrid part = load_stored_grid(with, o), fallback = load_stored_grid(without, o);
    CHECK(part.bytes == crop(whole, r).bytes);
    CHECK(fallback.bytes == part.bytes);
    CHECK(part.origin == whole.origin);
    // At least the region's active (nonzero) voxels, at most the blocks it meets.
    uint64_t inside = 0;
    for (size_t i = 0; i < part.voxel_count(); ++i) inside += part.get<double>(i) != 0.0;
    const uint64_t clipped = vdb_active_voxels_read(with, o);
    CHECK(clipped >= inside);
    CHECK(clipped <= most);
    CHECK(vdb_active_voxels_read(without, o) == density->activeVoxelCount());  // no statistics: read whole
  }
  // --vdb-box and --grid select as in a whole read.
  LoadOptions boxed;
  boxed.grid = "other";
  boxed.index_box = std::array<int, 6>{-2, 0, 0, 5, 3, 3};
  const StoredGrid whole_box = load_stored_grid(with, boxed);
  const VoxelBox r{glm::ivec3(1, 1, 1), glm::ivec3(7, 3, 2)};
  boxed.region = [&](glm::ivec3, glm::dvec3) { return r; };
  CHECK(load_stored_grid(with, boxed).bytes == crop(whole_box, r).bytes);
  CHECK(vdb_active_voxels_read(with, boxed) < other->activeVoxelCount());
  // An empty grid is refused as in a whole read.
  write_grids(dir / "empty.vdb", {openvdb::FloatGrid::create(0.0f)});
  LoadOptions any;
  any.region = [&](glm::ivec3 d, glm::dvec3) { return VoxelBox{glm::ivec3(0), d - 1}; };
  CHECK_THAT(load_error(dir / "empty.vdb", any), Catch::Contains("has no active voxels"));
}

TEST_CASE("convert to .vdb and back keeps every value, and the VDB renders like its source", "[vdb]") {
  TempDir dir;
  // A plume's densities in NRRD (mapped to [0,1] by min-max when read).
  REQUIRE(run_volrender("convert " VOLRENDER_SOURCE_DIR "/data/derived/bucky_32x32x32.a5.bin " + dir / "src.nrrd").exit_code == 0);
  auto r = run_volrender("convert " + dir / "src.nrrd" + " " + dir / "src.vdb");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("index box 0,0,0,31,31,31") != std::string::npos);
  LoadOptions full;
  full.index_box = std::array<int, 6>{0, 0, 0, 31, 31, 31};
  const Volume src = load_volume_file(dir / "src.nrrd", {});
  const StoredGrid back = load_stored_grid(dir / "src.vdb", full);
  REQUIRE(back.dims == src.dims);
  CHECK(back.spacing == src.source.file_spacing);
  CHECK(back.origin == src.source.file_origin);
  size_t differ = 0;
  for (size_t i = 0; i < src.density.size(); ++i) differ += back.get<float>(i) != src.density[i];
  CHECK(differ == 0);
  // Without a box: the active box, every value at its place.
  const StoredGrid active = load_stored_grid(dir / "src.vdb", {});
  CHECK(glm::all(glm::lessThanEqual(active.dims, src.dims)));
  // .vdb -> NRRD -> identical to reading the .vdb.
  REQUIRE(run_volrender("convert " + dir / "src.vdb" + " " + dir / "back.nrrd --vdb-box 0,0,0,31,31,31").exit_code == 0);
  CHECK(load_stored_grid(dir / "back.nrrd", {}).bytes == back.bytes);
  // Renders: identical bytes.
  const std::string render = "render --backend reference --width 24 --height 20 --light-offset 2,1,0 ";
  REQUIRE(run_volrender(render + "--volume " + dir / "src.nrrd" + " --out " + dir / "a.pfm").exit_code == 0);
  REQUIRE(run_volrender(render + "--volume " + dir / "src.vdb" + " --vdb-box 0,0,0,31,31,31 --out " + dir / "b.pfm").exit_code == 0);
  CHECK(read_text(dir / "a.pfm") == read_text(dir / "b.pfm"));
  // A tolerance leaves small densities inactive: they read as the background, 0.
  REQUIRE(run_volrender("convert " + dir / "src.nrrd" + " " + dir / "tol.vdb --vdb-tolerance 0.5").exit_code == 0);
  const StoredGrid tol = load_stored_grid(dir / "tol.vdb", full);
  size_t wrong = 0;
  for (size_t i = 0; i < src.density.size(); ++i)
    wrong += tol.get<float>(i) != (std::fabs(src.density[i]) > 0.5f ? src.density[i] : 0.0f);
  CHECK(wrong == 0);
  // Errors: option and format mismatches.
  r = run_volrender("convert " + dir / "src.nrrd" + " " + dir / "x.nrrd --vdb-tolerance 1");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--vdb-tolerance applies to .vdb output only") != std::string::npos);
}

namespace {
void check_vdb_sequence(const std::string& backend) {
  TempDir dir;
  // A growing plume: frame 0 active in a small box, frame 1 in a larger one; one transform.
  const auto xf = scale_translate(0.5, 0.5, 0.5, 1.0, 0.0, 0.0);
  auto f0 = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(2, 0, 2), openvdb::Coord(5, 3, 5), bump);
  auto f1 = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(0, 0, 1), openvdb::Coord(7, 9, 6), bump);
  f0->setTransform(xf);
  f1->setTransform(xf->copy());
  write_grids(dir / "f0.vdb", {f0});
  write_grids(dir / "f1.vdb", {f1});
  const std::string common = "render --backend " + backend + " --width 16 --height 12 ";
  REQUIRE(run_volrender(common + "--sequence " + dir / "f0.vdb" + " " + dir / "f1.vdb" + " --out " + dir / "s.pfm").exit_code == 0);
  // Each frame equals its file rendered alone in the union box 0,0,1..7,9,6.
  for (int f = 0; f < 2; ++f) {
    INFO("frame " << f);
    const std::string file = dir / ("f" + std::to_string(f) + ".vdb");
    REQUIRE(run_volrender(common + "--volume " + file + " --vdb-box 0,0,1,7,9,6 --out " + dir / "one.pfm").exit_code == 0);
    CHECK(read_text(dir / ("s_000" + std::to_string(f) + ".pfm")) == read_text(dir / "one.pfm"));
  }
  // Alone in its own box, frame 0 is framed differently.
  REQUIRE(run_volrender(common + "--volume " + dir / "f0.vdb" + " --out " + dir / "one.pfm").exit_code == 0);
  CHECK(read_text(dir / "s_0000.pfm") != read_text(dir / "one.pfm"));
}
}  // namespace

TEST_CASE("a VDB sequence renders in the union of its frames' boxes", "[vdb]") { check_vdb_sequence("reference"); }

TEST_CASE("a VDB sequence renders in the union of its frames' boxes on the device", "[device][vdb]") {
  check_vdb_sequence("opencl");
}

TEST_CASE("a VDB sequence needs one transform, VDB in every file or none, and a scene key gives its box", "[vdb]") {
  TempDir dir;
  auto a = make_grid<openvdb::FloatGrid>("density", openvdb::Coord(0), openvdb::Coord(3), bump);
  auto b = a->deepCopy();
  b->setTransform(openvdb::math::Transform::createLinearTransform(2.0));
  write_grids(dir / "a.vdb", {a});
  write_grids(dir / "b.vdb", {b});
  const std::string render = "render --backend reference --width 8 --height 8 --out " + dir / "s.png ";
  auto r = run_volrender(render + "--sequence " + dir / "a.vdb" + " " + dir / "b.vdb");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("one voxel size and transform in every file") != std::string::npos);
  CHECK(!std::filesystem::exists(dir / "s_0000.png"));
  r = run_volrender(render + "--sequence " + dir / "a.vdb " VOLRENDER_SOURCE_DIR "/data/derived/bucky_32x32x32.a5.bin");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("either every file or none is OpenVDB") != std::string::npos);
  // The box as a scene key, replayed: the same bytes as the flag.
  std::ofstream(dir / "scene.json") << "{\"volume\": \"" + dir / "a.vdb" + "\", \"vdb-box\": [0, 0, 0, 5, 5, 5]}";
  REQUIRE(run_volrender("render --backend reference --width 8 --height 8 --scene " + dir / "scene.json" + " --out " + dir / "x.pfm")
              .exit_code == 0);
  REQUIRE(run_volrender("render --backend reference --width 8 --height 8 --volume " + dir / "a.vdb" + " --vdb-box 0,0,0,5,5,5 --out " +
                        dir / "y.pfm")
              .exit_code == 0);
  CHECK(read_text(dir / "x.pfm") == read_text(dir / "y.pfm"));
  r = run_volrender("render --backend reference --width 8 --height 8 --volume " + dir / "a.vdb" + " --vdb-box 3,0,0,2,5,5 --out " +
                    dir / "y.pfm");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("each minimum must be at most its maximum") != std::string::npos);
}
