// Bad input, one test per class: every case in tests/malformed/cases.tsv (written by
// make_corpus.py) makes `info` and `convert` exit 2 with one stderr line that names the file and
// the problem, and leaves no output file. Bad option values are checked against data/ files.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <unistd.h>

#include "run_cli.h"
#include "util/error.h"
#include "volume/load.h"

using vr::test::line_count;
using vr::test::run_volrender;

namespace {

#define CORPUS VOLRENDER_SOURCE_DIR "/tests/malformed/"

struct Case {
  std::string cls, file, args, expect;
};

std::vector<Case> corpus_cases() {
  std::ifstream in(CORPUS "cases.tsv");
  REQUIRE(in);
  std::vector<Case> cases;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> f;
    size_t start = 0;
    for (size_t tab; (tab = line.find('\t', start)) != std::string::npos; start = tab + 1) f.push_back(line.substr(start, tab - start));
    f.push_back(line.substr(start));
    REQUIRE(f.size() == 4);
    cases.push_back({f[0], f[1], f[2], f[3]});
  }
  return cases;
}

const std::set<std::string> kClasses = {"payload", "mismatch", "datafile", "dims",     "voxels", "type",
                                        "encoding", "gzip",    "spacing",  "nonfinite", "header"};

// The few options cases.tsv uses, for loading in-process (where the sanitizers see it).
vr::LoadOptions options_from_args(const std::string& args) {
  vr::LoadOptions o;
  std::istringstream in(args);
  std::string flag, value;
  while (in >> flag >> value) {
    if (flag == "--dims") {
      std::array<long long, 3> d{};
      REQUIRE(std::sscanf(value.c_str(), "%lld,%lld,%lld", &d[0], &d[1], &d[2]) == 3);
      o.raw.dims = d;
    } else if (flag == "--dtype") {
      o.raw.dtype = value;
    } else if (flag == "--max-voxels") {
      o.limits.max_voxels = std::stoull(value);
    } else {
      FAIL("cases.tsv uses " << flag << ": teach options_from_args about it");
    }
  }
  return o;
}

// Loads every case of the class in-process, then runs both commands on it.
void check_class(const std::string& cls) {
  const std::string out_dir = "/tmp/vr_malformed_" + std::to_string(::getpid()) + "_" + cls;
  std::filesystem::remove_all(out_dir);
  std::filesystem::create_directories(out_dir);
  int count = 0;
  for (const Case& c : corpus_cases()) {
    if (c.cls != cls) continue;
    ++count;
    const std::string path = CORPUS + c.file;
    INFO(path);
    CHECK_THROWS_WITH(vr::load_stored_grid(path, options_from_args(c.args)),
                      Catch::StartsWith(path) && Catch::Contains(c.expect));
    for (const std::string& command : {"info --backend reference --volume '" + path + "' " + c.args,
                                       "convert '" + path + "' " + out_dir + "/out.nrrd " + c.args}) {
      INFO(command);
      const auto r = run_volrender(command);
      INFO(r.err);
      CHECK(r.exit_code == 2);
      CHECK(line_count(r.err) == 1);
      CHECK(r.err.rfind("volrender: error: " + path, 0) == 0);  // the line starts with the file
      CHECK(r.err.find(c.expect) != std::string::npos);
    }
  }
  CHECK(count > 0);
  CHECK(std::filesystem::is_empty(out_dir));  // no output and no temporary file
  std::filesystem::remove_all(out_dir);
}

}  // namespace

TEST_CASE("malformed: the corpus files and cases.tsv agree", "[formats][malformed]") {
  std::set<std::string> listed, classes;
  for (const Case& c : corpus_cases()) {
    listed.insert(c.file);
    classes.insert(c.cls);
  }
  CHECK(classes == kClasses);
  for (const auto& entry : std::filesystem::directory_iterator(CORPUS)) {
    const std::string name = entry.path().filename().string();
    if (name == "make_corpus.py" || name == "cases.tsv" || entry.path().extension() == ".part") continue;
    INFO(name);
    CHECK(listed.count(name) == 1);
  }
}

TEST_CASE("malformed: truncated or oversized payload", "[formats][malformed]") { check_class("payload"); }
TEST_CASE("malformed: header and payload sizes disagree", "[formats][malformed]") { check_class("mismatch"); }
TEST_CASE("malformed: missing or unreadable detached data file", "[formats][malformed]") { check_class("datafile"); }
TEST_CASE("malformed: zero, negative or absurd dims", "[formats][malformed]") { check_class("dims"); }
TEST_CASE("malformed: voxel counts beyond the limit are refused before allocating", "[formats][malformed]") {
  check_class("voxels");
}
TEST_CASE("malformed: unknown or unsupported element type", "[formats][malformed]") { check_class("type"); }
TEST_CASE("malformed: unknown or unsupported encoding", "[formats][malformed]") { check_class("encoding"); }
TEST_CASE("malformed: corrupt gzip or zlib stream", "[formats][malformed]") { check_class("gzip"); }
TEST_CASE("malformed: non-positive or non-finite spacing", "[formats][malformed]") { check_class("spacing"); }

TEST_CASE("malformed: NaN or Inf values are counted, or replaced with --nan-as", "[formats][malformed]") {
  check_class("nonfinite");
  const auto r = run_volrender("info --backend reference --nan-as 0.5 --volume '" CORPUS "nan.nrrd'");
  CHECK(r.exit_code == 0);
  vr::LoadOptions o;
  o.nan_as = 2.5f;
  const vr::StoredGrid g = vr::load_stored_grid(CORPUS "nan.nrrd", o);
  CHECK(g.value(2) == 2.5);
  CHECK(g.value(5) == 2.5);
  CHECK(g.value(7) == 7.0);
}

TEST_CASE("malformed: headers that break their format", "[formats][malformed]") {
  check_class("header");
  // A header line without end (binary data where text was expected) is refused, not buffered.
  const std::string path = "/tmp/vr_malformed_long_" + std::to_string(::getpid()) + ".nrrd";
  std::ofstream(path, std::ios::binary) << "NRRD0004\n" << std::string(100000, 'x');
  CHECK_THROWS_WITH(vr::load_stored_grid(path, {}), Catch::Contains("longer than 65536 bytes"));
  std::remove(path.c_str());
}

TEST_CASE("malformed: unknown option values and option misuse exit 2 with one line", "[formats][malformed][cli]") {
  const std::string raw = "info --backend reference --volume '" VOLRENDER_SOURCE_DIR "/data/cuda-samples/Bucky.raw' ";
  const std::string vtk = "info --backend reference --volume '" VOLRENDER_SOURCE_DIR "/data/vtk-data/ironProt.vtk' ";
  const std::pair<std::string, const char*> cases[] = {
      {raw + "--dims 32,32,32 --dtype int64", "usage error"},
      {raw + "--dims 32,32,32 --dtype uint8 --endian middle", "usage error"},
      {raw + "--dims 32,32 --dtype uint8", "usage error"},
      {raw + "--dims 32,32,32 --dtype uint8 --header-bytes -4", "usage error"},
      {raw + "--dims 32,32,32 --dtype uint8 --max-voxels 0", "usage error"},
      {raw + "--dims 32,32,32 --dtype uint8 --range 5,1", "HI must be greater than LO"},
      {raw + "--dims 32,32,32 --dtype uint8 --nan-as inf", "--nan-as"},
      {raw + "--dims 32,32,32 --dtype uint8 --spacing 1,0,1", "every spacing must be positive"},
      {raw + "--dims 0,32,32 --dtype uint8", "must all be positive"},
      {raw + "--dims 32,32,32 --dtype uint8 --max-voxels 1000", "exceeds the limit of 1000"},
      {raw + "--dims 32,32,32", "needs both --dims X,Y,Z and --dtype TYPE"},
      {raw + "--dims 32,32,33 --dtype uint8", "(truncated)"},
      {raw + "--dims 32,32,32 --dtype uint8 --header-bytes 1", "(truncated)"},
      {raw, "give --dims X,Y,Z and --dtype TYPE"},
      {vtk + "--spacing 1,1,1", "apply only to headerless raw input"},
      {vtk + "--header-bytes 10", "apply only to headerless raw input"},
      {"info --backend reference --volume /no/such/file.nrrd", "/no/such/file.nrrd: cannot open: no such file"},
      {"info --backend reference --volume /tmp", "/tmp: cannot read: it is a directory"},
  };
  for (const auto& [args, expect] : cases) {
    INFO(args);
    const auto r = run_volrender(args);
    INFO(r.err);
    CHECK(r.exit_code == 2);
    CHECK(line_count(r.err) == 1);
    CHECK(r.err.find(expect) != std::string::npos);
  }
}
