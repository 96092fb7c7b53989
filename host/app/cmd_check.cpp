// `volrender check`: the device-agreement report. A fixed set of small scenes that together take
// every kernel path (both interpolations and compositing orders, shadow rays and the light
// volume, the report classifier and a TF, every blend mode, orthographic, jitter, clipping,
// on-the-fly gradients, densities from a 3-D image) is rendered on every device of every
// OpenCL platform and with the reference, and each image is compared with the reference's by
// `compare`'s own metrics and tolerances (app/measure.h). What a user runs on a new machine or
// driver. This file prints the table and wires the command.
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/measure.h"
#include "util/error.h"
#include "util/file.h"
#include "util/interrupt.h"

namespace vr::app {
namespace {

void print_header() {
  std::printf("%-44s %-20s %-13s %-11s %-13s %-6s %9s\n", "device", "scene", "max_abs_error", "frac>1/255", "tolerance",
              "agree", "frame_ms");
}

// One device's rows: a figure row per compared scene, a row with the reason for an n/a or an error.
void print_device_rows(const cl::DeviceInfo& device, const std::vector<CheckResult>& results) {
  const std::string label = device.platform_name + ": " + device.name;
  for (const CheckResult& r : results) {
    if (r.status == "n/a" || r.status == "error") {
      std::printf("%-44.44s %-20s %-13s %-11s %-13s %-6s %9s  (%s)\n", label.c_str(), r.scene.c_str(), "-", "-", "-",
                  r.status.c_str(), "-", r.message.c_str());
    } else {
      char tol[32];
      std::snprintf(tol, sizeof(tol), "%.3g/%.3g", r.tolerance.max_abs, r.tolerance.max_frac_over);
      std::printf("%-44.44s %-20s %-13.3g %-11.3g %-13s %-6s %9.2f\n", label.c_str(), r.scene.c_str(), r.diff.max_abs_error,
                  r.diff.frac_over_1_255, tol, r.status.c_str(), r.frame_ms);
    }
  }
}

void print_reference_rows(const std::vector<CheckReference>& references) {
  for (const CheckReference& c : references)
    std::printf("%-44s %-20s %-13s %-11s %-13s %-6s %9.2f\n", "reference (scalar C++, 1 thread)", c.name, "0", "0", "-", "-",
                c.ms);
}

void print_summary(size_t devices, size_t scenes, const CheckTally& t) {
  std::printf("check: %zu device(s) x %zu scenes: %zu agree with the reference, %zu disagree or failed, %zu n/a\n", devices,
              scenes, t.agree, t.disagree, t.not_applicable);
}

}  // namespace

void add_check_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "check", "Render a fixed set of scenes covering every kernel path on every OpenCL device and compare each with the reference");
  auto json = std::make_shared<std::string>();
  auto platform = std::make_shared<std::string>();
  cmd->add_option("--json", *json, "also write every result as JSON");
  cmd->add_option("--platform", *platform,
                  "only this platform's devices: index, or substring of its name/vendor (default: every platform)");
  cmd->callback([json, platform] {
    install_interrupt_handler();
    const auto devices = cl::platform_devices(*platform);
    const std::vector<CheckReference> references = check_references();
    print_header();
    std::vector<std::vector<CheckResult>> results;
    for (const cl::DeviceInfo& device : devices) {
      results.push_back(check_device(device, references));
      print_device_rows(device, results.back());
    }
    print_reference_rows(references);
    const CheckTally t = tally(results);
    print_summary(devices.size(), references.size(), t);
    if (!json->empty()) write_file_atomically(*json, check_json(references, devices, results).dump(2) + "\n");
    if (t.disagree > 0)
      throw Error(kExitOutOfTolerance, std::to_string(t.disagree) + " device x scene result(s) disagree with the reference or failed");
  });
}

}  // namespace vr::app
