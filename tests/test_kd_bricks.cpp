// Sort-last bricks without MPI (distribute/kd_bricks.h, LoadOptions::region): the k-d split partitions
// the grid for any rank count, and a region read of every format equals the crop of the whole
// read. The MPI renders themselves: tests/mpi/test_bricks.sh.
#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <zlib.h>

#include "distribute/kd_bricks.h"
#include "temp_dir.h"
#include "util/error.h"
#include "volume/load.h"
#include "volume/vdb.h"
#include "volume/write.h"

using namespace vr;
using vr::test::TempDir;

namespace {

// How many bricks own world point p (half-open per axis, RenderSettings::Brick).
int owners(const std::vector<RenderSettings::Brick>& views, glm::vec3 p) {
  int n = 0;
  for (const auto& b : views)
    n += p.x >= b.own_min.x && p.x < b.own_max.x && p.y >= b.own_min.y && p.y < b.own_max.y && p.z >= b.own_min.z &&
         p.z < b.own_max.z;
  return n;
}

}  // namespace

TEST_CASE("k-d split: every voxel and every cell owned once, reads within 2 ghosts, for P = 1..7", "[bricks]") {
  const glm::ivec3 dims(23, 17, 11);
  const glm::vec3 origin(0.25f, -1.0f, 3.0f), spacing(0.5f, 0.75f, 1.25f);  // longest world axis: x (11), y (12), z (12.5)
  for (int P = 1; P <= 7; ++P) {
    CAPTURE(P);
    const KdBricks bricks = kd_split(dims, glm::dvec3(spacing), P);
    REQUIRE(int(bricks.owned.size()) == P);
    REQUIRE(int(bricks.splits.size()) == P - 1);
    std::vector<RenderSettings::Brick> views;
    for (int r = 0; r < P; ++r) {
      views.push_back(brick_view(bricks, r, origin, spacing));
      const VoxelBox o = bricks.owned[size_t(r)], read = brick_read_region(bricks, r);
      for (int a = 0; a < 3; ++a) {
        CHECK(o.hi[a] > o.lo[a]);
        CHECK(read.lo[a] == std::max(o.lo[a] - 2, 0));
        CHECK(read.hi[a] == std::min(o.hi[a] + 2, dims[a] - 1));
      }
    }
    // Voxel points (the last one on each axis included: it lies on the whole box's far face) and
    // cell centres, at the positions the renderer computes.
    for (int k = 0; k < dims.z; ++k)
      for (int j = 0; j < dims.y; ++j)
        for (int i = 0; i < dims.x; ++i) {
          const glm::vec3 p = origin + glm::vec3(i, j, k) * spacing;
          REQUIRE(owners(views, p) == 1);
          REQUIRE(owners(views, p + 0.5f * spacing) == 1);
        }
  }
  // The first cut is across the longest world axis (z: 10 * 1.25), at a position proportional
  // to the ranks on each side: 3 of 7 below.
  const KdBricks b7 = kd_split(dims, glm::dvec3(spacing), 7);
  CHECK(b7.splits[0].axis == 2);
  CHECK(b7.splits[0].plane == 4);  // round(10 * 3 / 7)
  CHECK(b7.splits[0].mid == 3);
  CHECK_THROWS_AS(kd_split(glm::ivec3(3, 2, 1), glm::dvec3(1.0), 3), InputError);
}

TEST_CASE("k-d split: docs/mpi.md's figure (P = 5 on 60 x 40 voxel steps) and its visibility order", "[bricks]") {
  const KdBricks b = kd_split(glm::ivec3(61, 41, 1), glm::dvec3(1.0), 5);
  REQUIRE(b.splits.size() == 4);
  const int want[4][2] = {{0, 24}, {1, 20}, {1, 13}, {0, 42}};  // (axis, plane) in split order
  for (int i = 0; i < 4; ++i) {
    CHECK(b.splits[size_t(i)].axis == want[i][0]);
    CHECK(b.splits[size_t(i)].plane == want[i][1]);
  }
  Camera cam;
  cam.position = {30.0f, 100.0f, 0.0f};
  cam.look_at = {30.0f, 20.0f, 0.0f};
  cam.up = {0.0f, 0.0f, 1.0f};
  CHECK(visibility_order(b, glm::vec3(0.0f), glm::vec3(1.0f), cam) == std::vector<int>{3, 4, 2, 1, 0});
}

TEST_CASE("visibility order: the side of each cut nearer the eye first", "[bricks]") {
  const KdBricks bricks = kd_split(glm::ivec3(33, 9, 9), glm::dvec3(1.0), 3);  // cuts across x only
  REQUIRE(bricks.splits.size() == 2);
  Camera cam;
  cam.position = {-10.0f, 4.0f, 4.0f};
  cam.look_at = {16.0f, 4.0f, 4.0f};
  CHECK(visibility_order(bricks, glm::vec3(0.0f), glm::vec3(1.0f), cam) == std::vector<int>{0, 1, 2});
  cam.position = {50.0f, 4.0f, 4.0f};
  CHECK(visibility_order(bricks, glm::vec3(0.0f), glm::vec3(1.0f), cam) == std::vector<int>{2, 1, 0});
  cam.position = {14.0f, 4.0f, -30.0f};  // between the planes at 11 and 22: the middle brick first
  const auto middle = visibility_order(bricks, glm::vec3(0.0f), glm::vec3(1.0f), cam);
  CHECK(middle[0] == 1);
  cam.projection = Projection::orthographic;  // looking towards -x from anywhere
  cam.position = {14.0f, 4.0f, 4.0f};
  cam.look_at = {0.0f, 4.0f, 4.0f};
  CHECK(visibility_order(bricks, glm::vec3(0.0f), glm::vec3(1.0f), cam) == std::vector<int>{2, 1, 0});
}

namespace {

StoredGrid ramp_grid(glm::ivec3 dims, DType t) {
  StoredGrid g;
  g.name = "ramp";
  g.format = "nrrd";
  g.dtype = t;
  g.dims = dims;
  g.spacing = glm::dvec3(0.5, 1.0, 2.0);
  g.origin = glm::dvec3(1.0, 2.0, 3.0);
  g.bytes.resize(g.voxel_count() * dtype_size(t));
  visit_dtype(t, [&](auto tag) {
    using T = decltype(tag);
    for (size_t i = 0; i < g.voxel_count(); ++i) g.set<T>(i, T((i * 37) % 251));
  });
  return g;
}

void check_region_read(const std::string& path, const LoadOptions& base, const VoxelBox& box) {
  CAPTURE(path);
  const StoredGrid whole = load_stored_grid(path, base);
  LoadOptions o = base;
  glm::ivec3 seen_dims{0};
  o.region = [&](glm::ivec3 d, glm::dvec3) {
    seen_dims = d;
    return box;
  };
  const StoredGrid part = load_stored_grid(path, o);
  CHECK(seen_dims == whole.dims);
  REQUIRE(part.region);
  CHECK(*part.region == box);
  CHECK(part.whole_dims == whole.dims);
  CHECK(part.dims == box.dims());
  CHECK(part.spacing == whole.spacing);
  CHECK(part.origin == whole.origin);
  CHECK(part.bytes == crop(whole, box).bytes);
  // Placed where the region lies in the whole volume's world box.
  const Volume wv = volume_from_grid(whole, base), pv = volume_from_grid(part, o);
  CHECK(pv.spacing == wv.spacing);
  CHECK(pv.origin == wv.position(box.lo.x, box.lo.y, box.lo.z));
  REQUIRE(pv.brick_of);
  CHECK(pv.brick_of->origin == wv.origin);
}

}  // namespace

TEST_CASE("region reads equal the crop of the whole read, for every format", "[bricks]") {
  TempDir dir;
  const glm::ivec3 dims(13, 9, 7);
  const VoxelBox box{glm::ivec3(2, 0, 3), glm::ivec3(9, 8, 6)};
  const StoredGrid u16 = ramp_grid(dims, DType::uint16), f32 = ramp_grid(dims, DType::float32);
  LoadOptions plain;
  write_nrrd(dir / "raw.nrrd", u16, false);
  write_nrrd(dir / "gz.nrrd", u16, true);
  write_nrrd(dir / "detached.nhdr", f32, true);
  check_region_read(dir / "raw.nrrd", plain, box);
  check_region_read(dir / "gz.nrrd", plain, box);
  check_region_read(dir / "detached.nhdr", plain, box);
  // Headerless raw, big-endian, after a header.
  {
    std::string bytes(16, 'h');
    std::vector<unsigned char> be = u16.bytes;
    swap_bytes(be.data(), u16.voxel_count(), 2);
    bytes.append(reinterpret_cast<const char*>(be.data()), be.size());
    dir.write("v.raw", bytes);
    LoadOptions raw;
    raw.raw.dims = std::array<long long, 3>{dims.x, dims.y, dims.z};
    raw.raw.dtype = "uint16";
    raw.raw.endian = "big";
    raw.raw.header_bytes = 16;
    check_region_read(dir / "v.raw", raw, box);
  }
  // The report's .bin.
  {
    StoredGrid iso = f32;
    iso.spacing = glm::dvec3(0.5);  // .bin has one spacing
    write_bin(dir / "v.bin", volume_from_grid(iso, plain));
    check_region_read(dir / "v.bin", plain, box);
  }
  // MetaImage: raw and zlib, attached (LOCAL).
  for (bool compressed : {false, true}) {
    std::string data(reinterpret_cast<const char*>(f32.bytes.data()), f32.bytes.size());
    if (compressed) {
      uLongf n = compressBound(uLong(data.size()));
      std::string z(n, '\0');
      REQUIRE(compress(reinterpret_cast<Bytef*>(&z[0]), &n, reinterpret_cast<const Bytef*>(data.data()), uLong(data.size())) == Z_OK);
      z.resize(n);
      data = z;
    }
    const std::string header = std::string("ObjectType = Image\nNDims = 3\nDimSize = 13 9 7\nElementType = MET_FLOAT\n") +
                               "ElementSpacing = 0.5 1 2\nBinaryData = True\nBinaryDataByteOrderMSB = False\n" +
                               (compressed ? "CompressedData = True\n" : "") + "ElementDataFile = LOCAL\n";
    const std::string path = dir.write(compressed ? "z.mha" : "r.mha", header + data);
    check_region_read(path, plain, box);
  }
  // VTK legacy binary (read by region) and ASCII (read whole, cropped).
  {
    std::vector<unsigned char> be = f32.bytes;
    swap_bytes(be.data(), f32.voxel_count(), 4);
    const std::string head = "# vtk DataFile Version 3.0\nramp\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 13 9 7\n"
                             "SPACING 0.5 1 2\nORIGIN 1 2 3\nPOINT_DATA 819\nSCALARS v float 1\nLOOKUP_TABLE default\n";
    check_region_read(dir.write("b.vtk", head + std::string(reinterpret_cast<const char*>(be.data()), be.size())), plain, box);
    std::string text = "# vtk DataFile Version 3.0\nramp\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 13 9 7\n"
                       "SPACING 0.5 1 2\nORIGIN 1 2 3\nPOINT_DATA 819\nSCALARS v float 1\nLOOKUP_TABLE default\n";
    for (size_t i = 0; i < f32.voxel_count(); ++i) text += std::to_string(int(f32.get<float>(i))) + "\n";
    check_region_read(dir.write("a.vtk", text), plain, box);
  }
  // OpenVDB: the dense copy over the region of the active box.
  {
    Volume v = volume_from_grid(f32, plain);
    for (float& d : v.density) d += 0.5f;  // every voxel active
    write_vdb(dir / "v.vdb", v, 0.0);
    check_region_read(dir / "v.vdb", plain, box);
  }
  // OpenVDB, active voxels far outside the region: a 4^3 block at the origin and one 200 voxels
  // away. The region read reads the grid clipped to the region, not the far block.
  {
    StoredGrid far = ramp_grid(glm::ivec3(204, 4, 4), DType::float32);
    for (size_t i = 0; i < far.voxel_count(); ++i) {
      const size_t x = i % 204;
      far.set<float>(i, x < 4 || x >= 200 ? 1.0f + float(i % 7) : 0.0f);  // zero: inactive
    }
    Volume v = volume_from_grid(far, plain);
    write_vdb(dir / "far.vdb", v, 0.0);
    const VoxelBox near{glm::ivec3(1, 0, 1), glm::ivec3(5, 3, 2)};
    check_region_read(dir / "far.vdb", plain, near);
    LoadOptions o = plain;
    o.region = [&](glm::ivec3, glm::dvec3) { return near; };
    const uint64_t whole = vdb_active_voxels_read(dir / "far.vdb", plain), part = vdb_active_voxels_read(dir / "far.vdb", o);
    CHECK(whole == 2 * 64);
    CHECK(part >= 3 * 4 * 2);  // the region's active voxels (x 1..3 of the near block)
    CHECK(part <= 64);         // none of the far block
  }
  // A region outside the grid is an input error.
  LoadOptions bad;
  bad.region = [](glm::ivec3 d, glm::dvec3) { return VoxelBox{glm::ivec3(0), d}; };
  CHECK_THROWS_AS(load_stored_grid(dir / "raw.nrrd", bad), InputError);
}
