// Volumes with several channels (docs/media.md): --channel NAME=FILE from NRRD and raw files, a
// .vdb's other grids resampled into the density's index box at their own transforms (against
// the analytic field they sample), the colour grid, NanoVDB (scalar channels; its colour grids
// refused), the refusals, `info`, scene files and `simulate`'s second channel. Built with the VDB tests: it writes its files with OpenVDB.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include "app/options.h"
#include "run_cli.h"
#include "temp_dir.h"
#include "util/error.h"
#include "volume/load.h"
#include "volume/write.h"

using namespace vr;
using vr::test::line_count;
using vr::test::read_text;
using vr::test::run_volrender;
using vr::test::TempDir;

namespace {

// A float32 grid of f(i,j,k) on dims, spacing 1, at `origin`.
template <class F>
StoredGrid float_grid(glm::ivec3 dims, F f, glm::dvec3 origin = glm::dvec3(0.0)) {
  StoredGrid g;
  g.name = "memory";
  g.format = "nrrd";
  g.dtype = DType::float32;
  g.dims = dims;
  g.origin = origin;
  g.bytes.resize(g.voxel_count() * 4);
  size_t i = 0;
  for (int k = 0; k < dims.z; ++k)
    for (int j = 0; j < dims.y; ++j)
      for (int x = 0; x < dims.x; ++x) g.set<float>(i++, float(f(x, j, k)));
  return g;
}

std::string load_error(const std::string& path, const LoadOptions& o) {
  try {
    load_volume_file(path, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

void write_grids(const std::string& path, const openvdb::GridPtrVec& grids) {
  openvdb::initialize();
  openvdb::io::File file(path);
  file.setCompression(openvdb::io::COMPRESS_ZIP);
  file.write(grids);
  file.close();
}

openvdb::math::Transform::Ptr scale_translate(double s, openvdb::Vec3d t) {
  openvdb::Mat4d m = openvdb::Mat4d::identity();
  m(0, 0) = s, m(1, 1) = s, m(2, 2) = s;
  m.setTranslation(t);
  return openvdb::math::Transform::createLinearTransform(m);
}

// The analytic field the resampled grids hold: linear, so trilinear interpolation reproduces it
// exactly wherever all eight corners are active.
double field(const openvdb::Vec3d& w) { return 1.0 + 0.5 * w.x() + 0.25 * w.y() - 0.125 * w.z(); }

// density: float grid, voxel size 1, index box 0..9 (world 0..9), values 0.1 + 0.01 i.
// temperature: float grid, voxel size 0.5 at (0.25, 0, 0), active on index 0..12 x 0..20 x 0..20
// (world x 0.25..6.25), background -1, values field(world).
// fuel: double grid, the density's transform, active on index 5..15 only, background 0.
// color: vec3s grid, the density's transform, (i, j, k) / 10.
void write_media_vdb(const std::string& path) {
  openvdb::initialize();
  auto density = openvdb::FloatGrid::create(0.0f);
  density->setName("density");
  density->setGridClass(openvdb::GRID_FOG_VOLUME);
  auto temperature = openvdb::FloatGrid::create(-1.0f);
  temperature->setName("temperature");
  temperature->setTransform(scale_translate(0.5, {0.25, 0.0, 0.0}));
  auto fuel = openvdb::DoubleGrid::create(0.0);
  fuel->setName("fuel");
  auto color = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
  color->setName("color");
  {
    auto d = density->getAccessor();
    auto c = color->getAccessor();
    for (int z = 0; z <= 9; ++z)
      for (int y = 0; y <= 9; ++y)
        for (int x = 0; x <= 9; ++x) {
          d.setValue({x, y, z}, 0.1f + 0.01f * float(x));
          c.setValue({x, y, z}, openvdb::Vec3s(float(x), float(y), float(z)) / 10.0f);
        }
    auto t = temperature->getAccessor();
    for (int z = 0; z <= 20; ++z)
      for (int y = 0; y <= 20; ++y)
        for (int x = 0; x <= 12; ++x) t.setValue({x, y, z}, float(field(temperature->indexToWorld(openvdb::Coord(x, y, z)))));
    auto f = fuel->getAccessor();
    for (int z = 5; z <= 15; ++z)
      for (int y = 5; y <= 15; ++y)
        for (int x = 5; x <= 15; ++x) f.setValue({x, y, z}, 2.0 + double(x + y + z));
  }
  write_grids(path, {density, temperature, fuel, color});
}

}  // namespace

TEST_CASE("channel files from NRRD and raw keep their stored values on the density's grid", "[channels]") {
  TempDir dir;
  const std::string d = (dir.path / "d.nrrd").string(), t = (dir.path / "t.nrrd").string();
  write_nrrd(d, float_grid({4, 3, 2}, [](int i, int, int) { return 10.0 + i; }), false);
  write_nrrd(t, float_grid({4, 3, 2}, [](int i, int j, int k) { return 300.0 + i + 10 * j + 100 * k; }), true);
  LoadOptions o;
  o.channels = {{"temperature", t}};
  const Volume v = load_volume_file(d, o);
  REQUIRE(v.channels.size() == 1);
  const Channel& c = v.channels[0];
  CHECK(c.name == "temperature");
  CHECK(v.find_channel("temperature") == &c);
  CHECK(v.density[1] == Approx(1.0f / 3.0f));  // the density mapped min..max as ever
  CHECK(c.values[0] == 300.0f);                // the channel as stored
  CHECK(c.values[v.index(3, 2, 1)] == 423.0f);
  CHECK(c.source.raw_min == 300.0);
  CHECK(c.source.raw_max == 423.0);
  CHECK(c.source.name == t);

  // Headerless raw: the volume's own raw options read the channel too.
  const std::string rd = (dir.path / "d.raw").string(), rt = (dir.path / "t.raw").string();
  std::ofstream(rd, std::ios::binary) << std::string("\x01\x02\x03\x04\x05\x06\x07\x08", 8);
  std::ofstream(rt, std::ios::binary) << std::string("\xc8\x00\x10\x20\x30\x40\x50\xff", 8);
  LoadOptions r;
  r.raw.dims = std::array<long long, 3>{2, 2, 2};
  r.raw.dtype = "uint8";
  r.channels = {{"heat", rt}};
  const Volume rv = load_volume_file(rd, r);
  REQUIRE(rv.channels.size() == 1);
  CHECK(rv.channels[0].values[0] == 200.0f);
  CHECK(rv.channels[0].values[7] == 255.0f);
  CHECK(rv.channels[0].source.dtype == "uint8");
}

TEST_CASE("channels of other dims or placement and bad names and the paths that do not carry channels are refused", "[channels]") {
  TempDir dir;
  const std::string d = (dir.path / "d.nrrd").string();
  write_nrrd(d, float_grid({4, 4, 4}, [](int i, int, int) { return i; }), false);
  const std::string small = (dir.path / "small.nrrd").string(), moved = (dir.path / "moved.nrrd").string();
  write_nrrd(small, float_grid({4, 4, 2}, [](int, int, int) { return 1; }), false);
  write_nrrd(moved, float_grid({4, 4, 4}, [](int, int, int) { return 1; }, {0.0, 0.5, 0.0}), false);
  LoadOptions o;
  o.channels = {{"temperature", small}};
  CHECK(load_error(d, o) == "--channel temperature=" + small + ": dims 4x4x2 differ from the volume's 4x4x4");
  o.channels = {{"temperature", moved}};
  CHECK(load_error(d, o) == "--channel temperature=" + moved + ": origin 0 0.5 0 differs from the volume's 0 0 0");
  for (const char* bad : {"den sity", "", "a/b", "t\xc3\xa9"}) {
    o.channels = {{bad, d}};
    CHECK(has(load_error(d, o), "a channel name is letters, digits"));
  }
  o.channels = {{"density", d}};
  CHECK(has(load_error(d, o), "'density' is the volume itself"));
  o.channels = {{"t", d}, {"t", d}};
  CHECK(has(load_error(d, o), "a second channel named 't'"));
  o.channels = {{"temperature", ""}};
  CHECK(load_error(d, o) == "--channel temperature: name a file (NAME=FILE): only a .vdb or .nvdb volume has grids of its own (" + d + ")");
  // Region reads (volrender-mpi --distribute bricks) do not carry channels.
  o.channels = {{"t", d}};
  o.region = [](glm::ivec3 dims, glm::dvec3) { return VoxelBox{{0, 0, 0}, dims - 1}; };
  StoredExtras extras;
  CHECK_THROWS_WITH(load_stored_grid(d, o, &extras), "--channel: channels are not carried by --distribute bricks (region reads)");
  CHECK_THROWS_WITH(load_stored_grid(d, o), "--channel: channels are not carried by --distribute bricks (region reads)");
  o.region = nullptr;
  CHECK_THROWS_WITH(plan_sequence({d, d}, o), "--channel does not apply to --sequence (one volume file and its channels)");
}

TEST_CASE("a .vdb's other grids resample into the density's index box at their own transforms", "[channels]") {
  TempDir dir;
  const std::string path = (dir.path / "media.vdb").string();
  write_media_vdb(path);
  LoadOptions o;
  o.channels = {{"fuel", ""}, {"temperature", ""}};
  o.read_color = true;
  const Volume v = load_volume_file(path, o);
  REQUIRE(v.dims == glm::ivec3(10));
  REQUIRE(v.channels.size() == 2);
  CHECK(v.channels[0].name == "fuel");  // the order given
  const Channel& t = v.channels[1];
  CHECK(t.name == "temperature");
  CHECK(has(t.source.mapping, "resampled"));
  CHECK(v.channels[0].source.mapping == "as stored");
  CHECK(v.channels[0].source.dtype == "float64");
  size_t checked = 0;
  for (int z = 0; z < 10; ++z)
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x) {
        INFO(x << "," << y << "," << z);
        const float got = t.values[v.index(x, y, z)];
        const openvdb::Vec3d w(x, y, z);  // density voxel size 1, no translation
        if (x >= 1 && x <= 6 && y <= 9 && z <= 9) {
          CHECK(got == Approx(field(w)).margin(1e-5));  // every corner active: the field itself
          ++checked;
        } else if (x == 0) {
          // Temperature index -0.5: halfway between an inactive voxel (background -1) and index 0.
          CHECK(got == Approx(0.5 * -1.0 + 0.5 * field({0.25, double(y), double(z)})).margin(1e-5));
        } else {
          CHECK(got == -1.0f);  // past its active region: its background
        }
        const float fuel = v.channels[0].values[v.index(x, y, z)];
        CHECK(fuel == (x >= 5 && y >= 5 && z >= 5 ? float(2 + x + y + z) : 0.0f));
      }
  CHECK(checked == 600);
  REQUIRE(v.color.size() == v.voxel_count());
  CHECK(v.color[v.index(3, 5, 7)].x == Approx(0.3f));
  CHECK(v.color[v.index(3, 5, 7)].y == Approx(0.5f));
  CHECK(v.color[v.index(3, 5, 7)].z == Approx(0.7f));
  // The colour only when asked for; channels only those named.
  const Volume plain = load_volume_file(path, {});
  CHECK(plain.channels.empty());
  CHECK(plain.color.empty());
  // The density box of --vdb-box: the channels follow it.
  LoadOptions boxed = o;
  boxed.index_box = std::array<int, 6>{2, 0, 0, 3, 0, 0};
  const Volume b = load_volume_file(path, boxed);
  REQUIRE(b.dims == glm::ivec3(2, 1, 1));
  CHECK(b.channels[1].values[0] == Approx(field({2, 0, 0})).margin(1e-5));
  CHECK(b.channels[1].values[1] == Approx(field({3, 0, 0})).margin(1e-5));
}

TEST_CASE("a .vdb channel the file lacks or of another type is refused naming the file's grids", "[channels]") {
  TempDir dir;
  const std::string path = (dir.path / "media.vdb").string();
  write_media_vdb(path);
  LoadOptions o;
  o.channels = {{"heat", ""}};
  // (OpenVDB lists a file's grids by name.)
  CHECK(load_error(path, o) == path + ": no grid named 'heat' for --channel heat (grids: color (vec3s), density (float), "
                                      "fuel (double), temperature (float))");
  o.channels = {{"color", ""}};
  CHECK(load_error(path, o) == path + ": grid 'color' holds vec3s values: a channel is a float or double grid");
  // The CLI: exit 2, one line, naming the grids.
  const auto r = run_volrender("info --backend reference --volume '" + path + "' --channel heat");
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(has(r.err, "no grid named 'heat' for --channel heat (grids: color (vec3s), density (float), fuel (double)"));
}

TEST_CASE("NanoVDB files carry channels like .vdb files", "[channels]") {
  TempDir dir;
  const std::string vdb = (dir.path / "media.vdb").string(), nvdb = (dir.path / "media.nvdb").string();
  write_media_vdb(vdb);
  openvdb::io::File file(vdb);
  file.open();
  const openvdb::GridPtrVecPtr grids = file.getGrids();
  file.close();
  std::vector<nanovdb::GridHandle<nanovdb::HostBuffer>> handles;
  for (const auto& g : *grids) {
    if (auto f = openvdb::gridPtrCast<openvdb::FloatGrid>(g)) handles.push_back(nanovdb::openToNanoVDB(*f));
    if (auto c = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) handles.push_back(nanovdb::openToNanoVDB(*c));
  }
  nanovdb::io::writeGrids(nvdb, handles);
  LoadOptions o;
  o.channels = {{"temperature", ""}};
  const Volume a = load_volume_file(vdb, o), b = load_volume_file(nvdb, o);
  REQUIRE(b.channels.size() == 1);
  CHECK(b.channels[0].values == a.channels[0].values);
  CHECK(b.color.empty());  // a vector NanoVDB grid is not read for the colour: refused where asked for
  o.read_color = true;
  CHECK(has(load_error(nvdb, o), "grid 'color': volrender reads colour grids from .vdb files, not .nvdb"));
  o.read_color = false;
  o.channels = {{"fuel", ""}};  // not written to the .nvdb
  INFO(load_error(nvdb, o));
  CHECK(has(load_error(nvdb, o), "no grid named 'fuel' for --channel fuel (grids: color (vec3s), density (float), temperature (float))"));
}

TEST_CASE("volrender info lists the channels with their ranges and scene files carry the channel list", "[channels]") {
  TempDir dir;
  const std::string d = (dir.path / "d.nrrd").string(), t = (dir.path / "t.nrrd").string();
  write_nrrd(d, float_grid({8, 8, 8}, [](int i, int j, int k) { return (i + j + k) % 5; }), false);
  write_nrrd(t, float_grid({8, 8, 8}, [](int i, int, int) { return 250.0 + i; }), false);
  auto r = run_volrender("info --backend reference --volume '" + d + "' --channel temperature='" + t + "'");
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "channels: 1\nchannel temperature: range 250 257, float32 from " + t + ", as stored\n"));
  r = run_volrender("info --backend reference --volume '" + d + "'");
  CHECK(has(r.out, "channels: 0\n"));
  const std::string vdb = (dir.path / "media.vdb").string();
  write_media_vdb(vdb);
  r = run_volrender("info --backend reference --volume '" + vdb + "' --channel fuel");
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "channel fuel: range 0 29, float64 from " + vdb + ", as stored\n"));
  INFO(r.out);
  CHECK(has(r.out, "color: range 0 0 0 .. 0.899999976 0.899999976 0.899999976\n"));

  // Dims that differ: exit 2, one line, no output.
  const std::string small = (dir.path / "small.nrrd").string(), png = (dir.path / "a.png").string();
  write_nrrd(small, float_grid({8, 8, 4}, [](int, int, int) { return 1; }), false);
  r = run_volrender("render --backend reference --width 8 --height 8 --volume '" + d + "' --channel t='" + small + "' --out '" + png + "'");
  CHECK(r.exit_code == 2);
  CHECK(line_count(r.err) == 1);
  CHECK(has(r.err, "dims 8x8x4 differ from the volume's 8x8x8"));
  CHECK(!std::filesystem::exists(png));
  const std::string vol = "info --backend reference --volume '" + d + "' ";
  for (const std::string& args : {vol + "--channel 'a b=x.nrrd'", vol + "--channel density=x.nrrd", vol + "--channel t=",
                                  vol + "--channel t=no-such.nrrd", std::string("info --procedural sphere --channel t=x.nrrd"),
                                  std::string("info --backend reference --channel t=x.nrrd")}) {
    INFO(args);
    r = run_volrender(args);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
  }

  // --dump-scene writes the list under `channel`; a scene replays it.
  const std::string scene = (dir.path / "s.json").string();
  r = run_volrender("render --backend reference --width 8 --height 8 --volume '" + d + "' --channel temperature='" + t +
                    "' --dump-scene '" + scene + "' --out '" + png + "'");
  REQUIRE(r.exit_code == 0);
  const std::string json = read_text(scene);
  CHECK(has(json, "\"channel\": [\n    \"temperature=" + t + "\"\n  ]"));
  r = run_volrender("render --backend reference --scene '" + scene + "' --out '" + png + "'");
  CHECK(r.exit_code == 0);
  std::filesystem::remove(t);  // the replay reads the channel: without its file it fails
  r = run_volrender("render --backend reference --scene '" + scene + "' --out '" + (dir.path / "b.png").string() + "'");
  CHECK(r.exit_code == 2);
  CHECK(has(r.err, t));
}

TEST_CASE("simulate writes density and temperature as NRRD files per channel or one .vdb with both grids", "[channels]") {
  TempDir dir;
  const std::string nrrd = (dir.path / "s.nrrd").string(), vdb = (dir.path / "s.vdb").string();
  const std::string common = "simulate --backend reference --dims 8,12,8 --steps 4 --every 2 --pressure-iterations 4 ";
  auto r = run_volrender(common + "--out '" + nrrd + "'");
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "temperature: " + (dir.path / "s_temperature_0000.nrrd").string() + " .. " +
                       (dir.path / "s_temperature_0001.nrrd").string()));
  r = run_volrender(common + "--out '" + vdb + "'");
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "grids: density, temperature"));
  for (const char* f : {"s_0000.nrrd", "s_0001.nrrd", "s_temperature_0000.nrrd", "s_temperature_0001.nrrd", "s_0000.vdb", "s_0001.vdb"})
    CHECK(std::filesystem::exists(dir.path / f));
  LoadOptions o;
  o.channels = {{"temperature", (dir.path / "s_temperature_0001.nrrd").string()}};
  const Volume a = load_volume_file((dir.path / "s_0001.nrrd").string(), o);
  REQUIRE(a.channels.size() == 1);
  CHECK(a.dims == glm::ivec3(8, 12, 8));
  CHECK(a.channels[0].source.raw_max > 0.1);  // the emitter is hot
  // The .vdb's grids over the whole grid (cells 0..n-1) read back the same values.
  LoadOptions v;
  v.channels = {{"temperature", ""}};
  v.index_box = std::array<int, 6>{0, 0, 0, 7, 11, 7};
  const Volume b = load_volume_file((dir.path / "s_0001.vdb").string(), v);
  REQUIRE(b.channels.size() == 1);
  CHECK(b.channels[0].values == a.channels[0].values);
  CHECK(b.source.file_origin == glm::dvec3(0.5));
  // A .vdb holds floats: a quantised --dtype is refused before any step.
  r = run_volrender(common + "--dtype uint8 --out '" + (dir.path / "q.vdb").string() + "'");
  CHECK(r.exit_code == 2);
  CHECK(has(r.err, "a .vdb holds float grids"));
  CHECK(!std::filesystem::exists(dir.path / "q_0000.vdb"));
}

TEST_CASE("the media classifier reads its emission grid and the colour from a .vdb unless a channel option gave it", "[channels]") {
  TempDir dir;
  const std::string vdb = (dir.path / "media.vdb").string(), nrrd = (dir.path / "d.nrrd").string();
  write_media_vdb(vdb);
  app::VolumeOptions v;
  v.volume_file = vdb;
  RenderSettings s;
  s.media.emission = "temperature";
  CHECK(v.for_render(s).channel.empty());  // another classifier reads no channel
  CHECK_FALSE(v.for_render(s).read_color);
  s.classifier = Classifier::media;
  const app::VolumeOptions m = v.for_render(s);
  CHECK(m.channel == std::vector<std::string>{"temperature"});
  CHECK(m.read_color);
  const Volume loaded = m.load();
  REQUIRE(loaded.find_channel("temperature"));
  CHECK(loaded.color.size() == loaded.voxel_count());
  v.channel = {"temperature=" + nrrd};  // given: not added twice
  CHECK(v.for_render(s).channel == v.channel);
  v.channel.clear();
  v.volume_file = nrrd;  // not a VDB file: nothing to name
  CHECK(v.for_render(s).channel.empty());
}

TEST_CASE("a smoke VDB with Blender's grid names renders as lit, tinted smoke and fire on device and reference", "[channels][media][device][cli]") {
  // Blender's fluid cache writes density, flame, heat, temperature and color side by side; here a
  // ball of smoke whose core burns, written with OpenVDB's API (docs/media.md).
  const TempDir dir;
  const std::string path = dir / "blender_smoke.vdb";
  auto density = openvdb::FloatGrid::create(0.0f), flame = openvdb::FloatGrid::create(0.0f);
  auto heat = openvdb::FloatGrid::create(0.0f), temperature = openvdb::FloatGrid::create(0.0f);
  auto color = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
  density->setName("density"), flame->setName("flame"), heat->setName("heat"), temperature->setName("temperature");
  color->setName("color");
  auto d = density->getAccessor();
  auto f = flame->getAccessor();
  auto h = heat->getAccessor();
  auto t = temperature->getAccessor();
  auto c = color->getAccessor();
  for (int k = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) {
        const double r = std::sqrt((i - 9.5) * (i - 9.5) + (j - 9.5) * (j - 9.5) + (k - 9.5) * (k - 9.5));
        const openvdb::Coord ijk(i, j, k);
        if (r < 9.0) d.setValue(ijk, float(1.0 - r / 9.0));
        if (r < 4.0) f.setValue(ijk, float(1.0 - r / 4.0));
        h.setValue(ijk, float(std::max(0.0, 1.0 - r / 12.0)));
        t.setValue(ijk, float(300.0 + 1200.0 * std::max(0.0, 1.0 - r / 8.0)));
        c.setValue(ijk, openvdb::Vec3s(0.9f, 0.6f + 0.02f * float(j), 0.4f));
      }
  write_grids(path, {density, flame, heat, temperature, color});
  const std::string scene = "--volume " + path + " --classifier media --width 32 --height 32 --light-dir 1,1,0.2 ";
  const std::pair<const char*, const char*> renders[] = {
      {"lit, tinted smoke", "--shadows rays"},
      {"fire from flame", "--emission flame --emission-scale 20 --shadows volume --light-volume-size 12"},
      {"fire from temperature in kelvin", "--emission temperature --emission-range 300,1500 --blackbody-kelvin 300,1500 --emission-scale 5"},
  };
  for (const auto& [what, flags] : renders) {
    INFO(what);
    const auto r = run_volrender("compare " + scene + flags);
    INFO(r.out << r.err);
    CHECK(r.exit_code == 0);
    CHECK(has(r.out, "within_tolerance: yes"));
  }
  // The colour is read and tints: the same smoke without a colour grid differs.
  const std::string plain = dir / "plain.vdb";
  write_grids(plain, {density, flame});
  const std::string a = dir / "a.pfm", b = dir / "b.pfm";
  REQUIRE(run_volrender("render " + scene + "--quiet --out " + a).exit_code == 0);
  REQUIRE(run_volrender("render --volume " + plain + " --classifier media --width 32 --height 32 --light-dir 1,1,0.2 --quiet --out " + b).exit_code == 0);
  const auto diff = run_volrender("diff " + a + " " + b);
  CHECK(!has(diff.out, "max_abs_error: 0\n"));
  // An unknown grid names the file's grids.
  const auto bad = run_volrender("render " + scene + "--emission fuel --out " + (dir / "x.png"));
  CHECK(bad.exit_code == 2);
  CHECK(line_count(bad.err) == 1);
  CHECK(has(bad.err, "fuel"));
  CHECK(has(bad.err, "flame"));
  CHECK(!std::filesystem::exists(dir / "x.png"));
}
