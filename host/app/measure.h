// `compare`, `bench` and `check` as functions returning their figures under the keys the
// commands print (compare) or write with --json (bench, check). The commands print them; the
// Python module returns them as dicts: one home for each measurement and its key names.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/render_options.h"
#include "cl/runtime.h"
#include "image/compare.h"

namespace vr::app {

// Renders the scene on the device of `ctx` and with the reference and compares the raw
// premultiplied RGBA. Keys in print order: device, density_fetch, gradients, the storage keys of
// bench --json (volume_device_bytes, storage, dense_device_bytes, brick_device_bytes or null,
// bricks {total, occupied} or null; storage printed as bench's "storage:" line), max_abs_error,
// mean_abs_error, max_alpha_error, mean_alpha_error, frac_over_1_255, tolerance_max_abs,
// tolerance_frac_over_1_255, tolerance_mean_abs, within_tolerance (a boolean; printed yes|no).
nlohmann::ordered_json compare_backends(const cl::Context& ctx, const Volume& volume, const RenderSettings& settings,
                                        const Camera& camera, std::optional<Tolerance> tolerance,
                                        const std::string& diff_path = "");
// --diff FILE, --tolerance MAX_ABS,MAX_FRAC and, given `json`, --json FILE of `compare` (the
// Python module returns the figures instead).
void add_compare_options(CLI::App& cmd, std::string& diff, std::vector<double>& tolerance, std::string* json = nullptr);
// The tolerance given, else none (the per-mode default, compare_tolerance).
std::optional<Tolerance> tolerance_from(const std::vector<double>& tolerance);
// `compare`'s stdout: one "key: value" line per key.
void print_compare(const nlohmann::ordered_json& report);

struct BenchConfig {
  int runs = 10, warmup = 2, reference_runs = 3;
  bool no_reference = false;
};
// --runs, --warmup, --reference-runs, --no-reference and --json FILE of `bench`.
void add_bench_options(CLI::App& cmd, BenchConfig& config, std::string& json);
// Times the scene's per-volume work and frames on the device (and the reference unless
// no_reference): the object `bench --json` writes. `scene_json`: the effective scene.
nlohmann::json bench_scene(const cl::Context& ctx, const Volume& volume, const RenderSettings& settings,
                           const Camera& camera, const BenchConfig& config,
                           nlohmann::json scene_json);
// `bench`'s table on stdout, from that object.
void print_bench(const nlohmann::json& j);

// `check`: a fixed set of small scenes (see measure.cpp) that together take every kernel path,
// each rendered with the reference and then on each device, compared by `compare`'s metrics.
struct CheckReference {
  const char* name;
  const char* flags;  // the scene's render flags as listed (TF: the transfer-function scene)
  Scene scene;
  Image image;          // the reference's frame
  double ms = 0;        // its render time (preparation included)
  double coverage = 0;  // fraction of pixels the volume shows in (a colour channel or opacity above 2/255)
};
// Renders every scene of the set with the reference.
std::vector<CheckReference> check_references();

struct CheckResult {
  std::string scene;
  std::string status;   // "yes", "no", "error", "n/a"
  std::string message;  // an error's text, or why the scene does not apply
  ImageDiff diff;
  Tolerance tolerance;
  double frame_ms = 0;
  std::string density_fetch, gradients;
};
// Every scene on one device, in the set's order; a device without a context gets an error in
// every scene. Rethrows only an interruption (Ctrl-C).
std::vector<CheckResult> check_device(const cl::DeviceInfo& device, const std::vector<CheckReference>& references);

struct CheckTally {
  size_t total = 0, agree = 0, disagree = 0, not_applicable = 0;  // disagree: "no" and "error"
};
CheckTally tally(const std::vector<std::vector<CheckResult>>& results);

// The object `check --json` writes: every scene, and per device its identity and results.
nlohmann::json check_json(const std::vector<CheckReference>& references, const std::vector<cl::DeviceInfo>& devices,
                          const std::vector<std::vector<CheckResult>>& results);

}  // namespace vr::app
