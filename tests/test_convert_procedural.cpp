// `volrender convert --procedural NAME[:N]`: a procedural volume written to every output format
// convert writes, read back voxel for voxel, rendered like the procedural volume itself, and the
// usage errors of mixing it with an input file or the file-only options.
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "run_cli.h"
#include "temp_dir.h"
#include "volume/load.h"
#include "volume/procedural.h"

using namespace vr;
using vr::test::line_count;
using vr::test::read_text;
using vr::test::run_volrender;
using vr::test::TempDir;

namespace {
// Voxels of `grid` (float32) that differ from `v`'s densities, or -1 if the grids differ in shape.
long long differing_voxels(const StoredGrid& grid, const Volume& v) {
  if (grid.dtype != DType::float32 || grid.dims != v.dims) return -1;
  long long n = 0;
  for (size_t i = 0; i < v.density.size(); ++i) n += grid.get<float>(i) != v.density[i];
  return n;
}
}  // namespace

TEST_CASE("convert --procedural writes the procedural volume voxel for voxel", "[formats][cli]") {
  TempDir dir;
  const Volume plume = make_procedural("plume:16", 3);  // 8x16x8
  auto r = run_volrender("convert --procedural plume:16 --seed 3 --out " + dir / "p.nrrd");
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("8x16x8") != std::string::npos);
  const StoredGrid nrrd = load_stored_grid(dir / "p.nrrd", {});
  CHECK(differing_voxels(nrrd, plume) == 0);
  CHECK(nrrd.spacing == plume.source.file_spacing);
  CHECK(nrrd.origin == plume.source.file_origin);
  // The seed reaches the generator: another seed, another plume.
  REQUIRE(run_volrender("convert --procedural plume:16 --seed 4 " + dir / "q.nhdr --encoding gzip").exit_code == 0);
  CHECK(differing_voxels(load_stored_grid(dir / "q.nhdr", {}), plume) > 0);
  CHECK(differing_voxels(load_stored_grid(dir / "q.nhdr", {}), make_procedural("plume:16", 4)) == 0);
  // .bin: the densities as rendered (as stored, for a procedural volume).
  REQUIRE(run_volrender("convert --procedural sphere:8 " + dir / "s.bin").exit_code == 0);
  CHECK(load_volume_file(dir / "s.bin", {}).density == make_procedural("sphere:8", 1).density);
  // .vdb over the whole grid; --vdb-tolerance leaves small densities inactive (the background, 0).
  LoadOptions full;
  full.index_box = std::array<int, 6>{0, 0, 0, 7, 15, 7};
  REQUIRE(run_volrender("convert --procedural plume:16 --seed 3 --out " + dir / "p.vdb").exit_code == 0);
  CHECK(differing_voxels(load_stored_grid(dir / "p.vdb", full), plume) == 0);
  REQUIRE(run_volrender("convert --procedural plume:16 --seed 3 --vdb-tolerance 0.25 --out " + dir / "t.vdb").exit_code == 0);
  const StoredGrid tol = load_stored_grid(dir / "t.vdb", full);
  size_t wrong = 0;
  for (size_t i = 0; i < plume.density.size(); ++i)
    wrong += tol.get<float>(i) != (plume.density[i] > 0.25f ? plume.density[i] : 0.0f);
  CHECK(wrong == 0);
}

TEST_CASE("a VDB written by convert --procedural renders like the procedural volume", "[vdb][cli]") {
  TempDir dir;
  REQUIRE(run_volrender("convert --procedural plume:16 --seed 3 " + dir / "p.vdb").exit_code == 0);
  // As the NRRD-to-VDB test: identical bytes once read over the whole grid (the active box of a
  // plume is smaller than its grid, and would frame the camera differently).
  const std::string render = "render --backend reference --width 24 --height 20 --light-offset 2,1,0 ";
  REQUIRE(run_volrender(render + "--procedural plume:16 --seed 3 --out " + dir / "a.pfm").exit_code == 0);
  REQUIRE(run_volrender(render + "--volume " + dir / "p.vdb --vdb-box 0,0,0,7,15,7 --out " + dir / "b.pfm").exit_code == 0);
  CHECK(read_text(dir / "a.pfm") == read_text(dir / "b.pfm"));
  REQUIRE(run_volrender(render + "--procedural plume:16 --seed 4 --out " + dir / "c.pfm").exit_code == 0);
  CHECK(read_text(dir / "a.pfm") != read_text(dir / "c.pfm"));
}

TEST_CASE("convert --procedural excludes an input file and the file options", "[formats][cli]") {
  TempDir dir;
  REQUIRE(run_volrender("convert --procedural sphere:8 " + dir / "in.nrrd").exit_code == 0);
  // Every file-only option: CLI11's exclusion, named.
  for (const std::string option : {"--dims 8,8,8", "--dtype uint8", "--endian big", "--spacing 1,1,1", "--header-bytes 4",
                                   "--range 0,1", "--nan-as 0", "--grid density", "--vdb-box 0,0,0,1,1,1"}) {
    INFO(option);
    const auto r = run_volrender("convert --procedural sphere:8 " + dir / "x.nrrd " + option);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find("--procedural excludes " + option.substr(0, option.find(' '))) != std::string::npos);
  }
  // An input file beside it, two outputs, no output, a bad spec or size, no input at all.
  for (const std::string& args : std::vector<std::string>{
           "convert " + dir / "in.nrrd" + " --procedural sphere:8 " + dir / "x.nrrd",
           "convert --procedural sphere:8 --out " + dir / "x.nrrd " + dir / "y.nrrd", "convert --procedural cube " + dir / "x.nrrd",
           std::string("convert --procedural sphere:8"), "convert --procedural sphere:8 " + dir / "x.png", std::string("convert"),
           "convert --procedural sphere:4096 --max-voxels 1000 " + dir / "x.nrrd"}) {
    INFO(args);
    const auto r = run_volrender(args);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.rfind("volrender:", 0) == 0);
  }
  CHECK(dir.entries() == std::vector<std::string>{"in.nrrd"});  // nothing written
}
