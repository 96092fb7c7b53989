// `volrender check`: the device-agreement table and its JSON on the test device's platform,
// every scene present and agreeing; a planted fault in one kernel path makes exactly that
// scene disagree (exit 1), a kernel that does not build makes every scene an error.
#include <cstdlib>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "device_fixture.h"
#include "run_cli.h"

using vr::test::run_volrender;

namespace {

std::string tmp(const std::string& name) { return "/tmp/vr_cli_check_" + std::to_string(::getpid()) + "_" + name; }

// The fixture device's platform, quoted for the shell: `check` then runs on the same driver as
// the other device tests (VOLRENDER_PLATFORM pins it per test pass).
std::string platform_arg() { return "--platform '" + vr::test::device_context().device().platform_name + "'"; }

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(vr::test::read_text(path)); }

// Copies of the kernels with one edit (perl -pi EXPR FILE) in a private folder.
std::string planted_kernels(const std::string& name, const std::string& file, const std::string& perl) {
  const std::string dir = tmp(name);
  const std::string cmd = "rm -rf " + dir + " && mkdir -p " + dir + " && cp '" VOLRENDER_SOURCE_DIR "'/kernels/* " + dir +
                          " && perl -pi -e '" + perl + "' " + dir + "/" + file;
  REQUIRE(std::system(cmd.c_str()) == 0);
  return dir;
}

}  // namespace

TEST_CASE("check renders every scene on the device, agrees with the reference and writes JSON", "[device][cli][check]") {
  const std::string json = tmp("check.json");
  const auto r = run_volrender("check " + platform_arg() + " --json " + json);
  INFO(r.out << r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.out.find("max_abs_error") != std::string::npos);
  CHECK(r.out.find("reference (scalar C++, 1 thread)") != std::string::npos);
  CHECK(r.out.find(" 0 disagree or failed") != std::string::npos);
  // The table's layout, line by line: the header, a row per device x scene (figures, or the
  // reason for an n/a), a reference row per scene, the summary.
  std::istringstream lines(r.out);
  std::string line;
  REQUIRE(std::getline(lines, line));
  CHECK(line ==
        "device                                       scene                max_abs_error frac>1/255  tolerance     agree   frame_ms");
  const std::regex device_row(R"(.{44} [a-z-]{1,20} +(\S+ +\S+ +\S+/\S+ +(yes|no) +\d+\.\d\d|- +- +- +(n/a|error) +-  \(.+\)))");
  const std::regex reference_row(R"(reference \(scalar C\+\+, 1 thread\) {13}[a-z-]{1,20} +0 {13}0 {11}- {13}- +\d+\.\d\d)");
  const std::regex summary(R"(check: \d+ device\(s\) x \d+ scenes: \d+ agree with the reference, \d+ disagree or failed, \d+ n/a)");
  size_t device_rows = 0, reference_rows = 0, summaries = 0;
  while (std::getline(lines, line)) {
    INFO(line);
    const bool ok = std::regex_match(line, device_row) || std::regex_match(line, reference_row) || std::regex_match(line, summary);
    CHECK(ok);
    if (std::regex_match(line, reference_row)) ++reference_rows;
    else if (std::regex_match(line, summary)) ++summaries;
    else ++device_rows;
  }
  const auto j = read_json(json);
  CHECK(j["all_agree"] == true);
  // Every kernel path the check promises is among its scenes.
  std::set<std::string> names;
  for (const auto& s : j["scenes"]) {
    names.insert(s["name"].get<std::string>());
    INFO(s.dump());
    CHECK(s["reference_coverage"].get<double>() > 0.02);  // every scene renders something (the plume: 5 %)
  }
  for (const char* want : {"trilinear-forward", "trilinear-backward", "nearest-forward", "nearest-backward", "shadow-rays",
                           "light-volume", "tf", "mip", "minip", "average", "isosurface", "orthographic", "jitter", "clip",
                           "on-the-fly", "image-fetch"})
    CHECK(names.count(want) == 1);
  REQUIRE(j["devices"].size() >= 1);
  CHECK(reference_rows == names.size());
  CHECK(device_rows == j["devices"].size() * names.size());
  CHECK(summaries == 1);
  for (const auto& d : j["devices"]) {
    CHECK(d["platform"] == vr::test::device_context().device().platform_name);
    REQUIRE(d["results"].size() == names.size());
    for (const auto& row : d["results"]) {
      INFO(d["device"] << " " << row.dump());
      const std::string status = row["within_tolerance"];
      // n/a only for the image path on a device without (float) 3-D images.
      CHECK((status == "yes" || (status == "n/a" && row["scene"] == "image-fetch")));
      if (status == "yes") {
        CHECK(row["max_abs_error"].get<double>() <= row["tolerance_max_abs"].get<double>());
        CHECK(row["frame_ms"].get<double>() > 0.0);
        CHECK(row["density_fetch"] == (row["scene"] == "image-fetch" ? "image" : "buffer"));
        CHECK(row["gradients"] == (row["scene"].get<std::string>().rfind("on-the-fly", 0) == 0 ? "on-the-fly" : "stored"));
      }
    }
  }
  std::remove(json.c_str());
}

TEST_CASE("check fails exactly the scene whose kernel path is wrong, and every scene when kernels do not build",
          "[device][cli][check]") {
  const std::string json = tmp("fault.json");
  // Halve the light volume's transmittance: only --shadows volume reads it.
  const std::string dir = planted_kernels("halved_light", "macrocell.cl",
                                          "s/= shadow_transmittance\\(density, P, p, &unused\\)/= 0.5f * shadow_transmittance(density, P, p, &unused)/");
  REQUIRE(vr::test::read_text(dir + "/macrocell.cl").find("0.5f * shadow_transmittance") != std::string::npos);
  auto r = run_volrender("check " + platform_arg() + " --json " + json,
                         "VOLRENDER_KERNEL_DIR=" + dir);
  INFO(r.out << r.err);
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("volrender: error:") == 0);
  CHECK(vr::test::line_count(r.err) == 1);
  auto j = read_json(json);
  CHECK(j["all_agree"] == false);
  for (const auto& d : j["devices"])
    for (const auto& row : d["results"]) {
      INFO(row.dump());
      if (row["scene"] == "light-volume")
        CHECK(row["within_tolerance"] == "no");
      else
        CHECK(row["within_tolerance"] != "no");
    }
  // A kernel that does not build: an error in every scene, still one table and exit 1.
  const std::string broken = planted_kernels("broken", "raymarch.cl", "$_ .= \"this is not OpenCL C;\\n\" if eof");
  r = run_volrender("check " + platform_arg() + " --json " + json, "VOLRENDER_KERNEL_DIR=" + broken);
  CHECK(r.exit_code == 1);
  j = read_json(json);
  for (const auto& d : j["devices"])
    for (const auto& row : d["results"]) {
      INFO(row.dump());
      CHECK((row["within_tolerance"] == "error" || (row["within_tolerance"] == "n/a" && row["scene"] == "image-fetch")));
    }
  std::system(("rm -rf " + dir + " " + broken).c_str());
  std::remove(json.c_str());
}
