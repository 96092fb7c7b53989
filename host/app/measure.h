// `compare` and `bench` as functions returning their figures under the keys the commands print
// (compare) or write with --json (bench). The commands print them; the Python module returns
// them as dicts: one home for each measurement and its key names.
#pragma once
#include <optional>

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

}  // namespace vr::app
