// The figures of `compare`, `bench` and `check` (see measure.h); the commands only parse and print.
#include "app/measure.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <thread>

#include "app/options.h"
#include "reference/reference_backend.h"
#include "render/device_backend.h"
#include "util/error.h"
#include "util/interrupt.h"

namespace vr::app {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

struct Stats {
  double median = 0, min = 0, max = 0;
};
Stats stats(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return {n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]), v.front(), v.back()};
}

// The layout the volume took on the device, under the keys bench --json and compare share:
// its device bytes, the storage, the dense bytes and the brick bytes when planned (null when
// dense was asked for), and the brick counts when bricks are used (else null).
nlohmann::ordered_json storage_keys(const DeviceVolume& dv) {
  nlohmann::ordered_json j;
  j["volume_device_bytes"] = dv.device_bytes();
  j["storage"] = mode_name(dv.storage());
  j["dense_device_bytes"] = dv.dense_bytes();
  j["brick_device_bytes"] = dv.planned_brick_bytes() > 0 ? nlohmann::ordered_json(dv.planned_brick_bytes()) : nullptr;
  j["bricks"] = dv.storage() == Storage::bricks
                    ? nlohmann::ordered_json({{"total", dv.brick_count()},
                                              {"occupied", dv.occupied_bricks()},
                                              {"atlas_buffers", std::max<size_t>(dv.brick_layout().pages, 1)}})
                    : nullptr;
  return j;
}

// "storage: LAYOUT[, K of N bricks stored[, atlas in P buffers]] (dense X MiB[, bricks Y MiB])"
// from those keys.
template <class Json>
void print_storage(const Json& j) {
  std::printf("storage: %s", j["storage"].template get<std::string>().c_str());
  if (!j["bricks"].is_null())
    std::printf(", %zu of %zu bricks stored", j["bricks"]["occupied"].template get<size_t>(),
                j["bricks"]["total"].template get<size_t>());
  if (!j["bricks"].is_null() && j["bricks"]["atlas_buffers"].template get<size_t>() > 1)
    std::printf(", atlas in %zu buffers", j["bricks"]["atlas_buffers"].template get<size_t>());
  std::printf(" (dense %.1f MiB", double(j["dense_device_bytes"].template get<size_t>()) / (1024.0 * 1024.0));
  if (!j["brick_device_bytes"].is_null())
    std::printf(", bricks %.1f MiB", double(j["brick_device_bytes"].template get<size_t>()) / (1024.0 * 1024.0));
  std::printf(")\n");
}

// The device's side of a bench: per-volume work once, warm-up frames (the first compiles), then
// the timed frames.
struct DeviceTimes {
  double preprocess_wall_ms = 0, warmup_wall_ms = 0;
  // Made by the first frame, reused by the others.
  double light_volume_ms = 0, leap_codes_ms = 0, preintegration_ms = 0;
  Stats wall, kernel, readback, upload;
  FrameTimes last;
};

DeviceTimes time_device(DeviceBackend& device, const Volume& v, const RenderSettings& s, const Camera& cam,
                        const BenchConfig& config) {
  DeviceTimes t;
  // Per-volume work, once: upload, gradients, max norm.
  const auto t_pre = Clock::now();
  device.prepare(v, s);
  t.preprocess_wall_ms = ms_since(t_pre);
  DeviceRenderer& renderer = device.renderer();
  renderer.set_progress_threshold(0);
  const auto t_compile = Clock::now();
  for (int i = 0; i < std::max(config.warmup, 1); ++i) {
    device.render(s, cam);  // the first one compiles
    t.light_volume_ms += renderer.last_times().light_volume_ms;
    t.leap_codes_ms += renderer.last_times().leap_codes_ms;
    t.preintegration_ms += renderer.last_times().preintegration_ms;
  }
  t.warmup_wall_ms = ms_since(t_compile);

  std::vector<double> wall, kernel, readback, upload;
  for (int i = 0; i < config.runs; ++i) {
    throw_if_interrupted();
    const auto t0 = Clock::now();
    device.render(s, cam);
    wall.push_back(ms_since(t0));
    t.last = renderer.last_times();
    kernel.push_back(t.last.kernel_ms);
    readback.push_back(t.last.readback_ms);
    upload.push_back(t.last.upload_ms);
  }
  t.wall = stats(wall), t.kernel = stats(kernel), t.readback = stats(readback), t.upload = stats(upload);
  return t;
}

// The same frame through the scalar reference, on one thread: its keys of bench --json (null
// without it). Median over reference_runs frames against the device median, and minimum
// against minimum: on a shared machine the minimums are the steadier pair.
struct ReferenceTimes {
  nlohmann::json ms = nullptr, min_ms = nullptr, speedup = nullptr, speedup_min = nullptr, samples = nullptr;
};

ReferenceTimes time_reference(const Volume& v, const RenderSettings& s, const Camera& cam, const BenchConfig& config,
                              const Stats& device_wall) {
  ReferenceTimes out;
  if (config.no_reference) return out;
  reference::ReferenceBackend reference;
  const auto t0 = Clock::now();
  reference.prepare(v, s);
  const double ref_pre = ms_since(t0);
  std::vector<double> ref_times;
  SampleTotals counts;
  for (int i = 0; i < config.reference_runs; ++i) {
    throw_if_interrupted();
    const auto t1 = Clock::now();
    counts = reference.render(s, cam).samples;
    ref_times.push_back(ms_since(t1));
  }
  const Stats ref = stats(ref_times);
  out.ms = ref.median;
  out.min_ms = ref.min;
  out.speedup = ref.median / device_wall.median;
  out.speedup_min = ref.min / device_wall.min;
  out.samples = {{"primary", counts.primary}, {"shadow", counts.shadow}, {"preprocess_ms", ref_pre},
                 {"runs", config.reference_runs}};
  return out;
}

// name, render flags. 48x40 pixels on 32-voxel volumes keeps the whole check to seconds per
// device. Densities come from the buffer except in `image-fetch` (automatic would pick images on
// GPUs, whose filtering is compared separately), gradients are stored except in `on-the-fly`.
struct CheckScene {
  const char* name;
  const char* flags;
};
constexpr const char* kTf = "--procedural marschner-lobb:24 --colormap magma --opacity-points 0:0,0.2:0,0.6:0.3,1:0.6";
const CheckScene kScenes[] = {
    {"trilinear-forward", "--procedural plume:32"},
    {"trilinear-backward", "--procedural plume:32 --composite backward"},
    {"nearest-forward", "--procedural plume:32 --interp nearest"},
    {"nearest-backward", "--procedural plume:32 --interp nearest --composite backward"},
    {"shadow-rays", "--procedural plume:32 --shadows rays --light-offset 5,0,0"},
    {"light-volume", "--procedural plume:32 --shadows volume --light-offset 5,0,0"},
    {"tf", "TF --headlight --shadows rays"},
    {"tf-gradient-opacity", "TF --gradient-opacity --one-sided --composite backward"},
    {"mip", "TF --blend mip"},
    {"minip", "TF --blend minip"},
    {"average", "TF --blend average"},
    {"isosurface", "TF --blend isosurface --iso 0.5 --headlight"},
    {"orthographic", "TF --projection orthographic --azimuth 30 --elevation 15"},
    {"jitter", "--procedural plume:32 --jitter --frame 3"},
    {"clip", "TF --clip x:0.2:0.8 --clip z:0.1:0.7 --shadows rays"},
    {"on-the-fly", "--procedural plume:32 --gradients on-the-fly --shadows rays --light-offset 5,0,0"},
    {"on-the-fly-tf", "TF --gradients on-the-fly --interp nearest --gradient-opacity"},
    {"image-fetch", "--procedural plume:32 --density-fetch image --shadows rays --light-offset 5,0,0"},
    {"media", "--procedural plume:32 --classifier media --shadows rays --light-dir 1,1,0.5 --absorb 1,2,3"},
    {"media-light-volume", "--procedural plume:32 --classifier media --shadows volume --phase-g 0.5 --composite backward"},
};

Scene load_check_scene(const CheckScene& c) {
  std::string flags = c.flags;
  if (flags.rfind("TF", 0) == 0) flags = kTf + flags.substr(2);
  flags = "--width 48 --height 40 " + flags;
  if (flags.find("--density-fetch") == std::string::npos) flags += " --density-fetch buffer";
  if (flags.find("--gradients") == std::string::npos) flags += " --gradients stored";
  CLI::App parser;
  VolumeOptions volume;
  RenderOptions render;
  add_volume_options(parser, volume);
  add_render_options(parser, render);
  parser.parse(flags, false);
  return load_scene(volume, render);
}

// One scene on one device: a warm-up frame (it compiles the kernels), then the timed one.
CheckResult check_on_device(DeviceBackend& device, const char* name, const Scene& scene, const Image& reference) {
  CheckResult r;
  r.scene = name;
  const RenderSettings& s = scene.settings;
  const cl::DeviceInfo& info = device.context().device();
  try {
    if (s.density_fetch == DensityFetch::image && !info.image_support) {
      r.status = "n/a";
      r.message = "no image support";
      return r;
    }
    try {
      device.prepare(scene.volume, s);
    } catch (const cl::DeviceLimitError& e) {
      if (s.density_fetch != DensityFetch::image) throw;
      r.status = "n/a";  // e.g. no CL_R/CL_FLOAT 3-D images: the buffer serves such devices
      r.message = e.what();
      return r;
    }
    device.render(s, scene.camera);
    const auto t0 = Clock::now();
    const Image img = device.render(s, scene.camera).rgba;
    r.frame_ms = ms_since(t0);
    throw_if_interrupted();
    const DeviceVolume& dv = device.volume();
    const bool sampler = dv.density_fetch() == DensityFetch::image;
    const bool gpu = (info.type & CL_DEVICE_TYPE_GPU) && !(info.type & CL_DEVICE_TYPE_CPU);
    r.density_fetch = sampler ? "image" : "buffer";
    r.gradients = dv.gradient_storage() == GradientStorage::stored ? "stored" : "on-the-fly";
    r.diff = compare_images(reference, img);
    r.tolerance = compare_tolerance(s, sampler && gpu);
    r.status = within(r.diff, r.tolerance) ? "yes" : "no";
  } catch (const Error& e) {
    if (e.exit_code() == kExitInterrupted) throw;
    r.status = "error";
    r.message = e.what();
  }
  return r;
}

}  // namespace

nlohmann::ordered_json compare_backends(const cl::Context& ctx, const Volume& v, const RenderSettings& s,
                                        const Camera& cam, std::optional<Tolerance> tolerance,
                                        const std::string& diff_path) {
  DeviceBackend device(ctx);
  device.prepare(v, s);
  const Image dev = device.render(s, cam).rgba;
  reference::ReferenceBackend reference;
  reference.prepare(v, s);
  const Image ref = reference.render(s, cam).rgba;
  const DeviceVolume& dv = device.volume();
  const cl::DeviceInfo& info = ctx.device();
  throw_if_interrupted();
  const ImageDiff d = compare_images(ref, dev);
  const Tolerance tol = tolerance.value_or(compare_tolerance(s));
  if (!diff_path.empty()) write_diff_heatmap(diff_path, d, 4.0 / 255.0);
  nlohmann::ordered_json r;
  r["device"] = info.name + " (" + info.platform_name + ")";
  r["density_fetch"] = mode_name(dv.density_fetch());
  r["gradients"] = mode_name(dv.gradient_storage());
  r.update(storage_keys(dv));
  r["max_abs_error"] = d.max_abs_error;
  r["mean_abs_error"] = d.mean_abs_error;
  r["max_alpha_error"] = d.max_alpha_error;
  r["mean_alpha_error"] = d.mean_alpha_error;
  r["frac_over_1_255"] = d.frac_over_1_255;
  r["tolerance_max_abs"] = tol.max_abs;
  r["tolerance_frac_over_1_255"] = tol.max_frac_over;
  r["tolerance_mean_abs"] = tol.max_mean;
  r["within_tolerance"] = within(d, tol);
  return r;
}

void add_compare_options(CLI::App& cmd, std::string& diff, std::vector<double>& tolerance, std::string* json) {
  cmd.add_option("--diff", diff, "write a difference heat map PNG (full scale 4/255)");
  if (json) cmd.add_option("--json", *json, "also write every figure as JSON (written out of tolerance too)");
  cmd.add_option("--tolerance", tolerance, "MAX_ABS,MAX_FRAC_OVER_1_255 (default per mode, see README)")
      ->delimiter(',')
      ->expected(2);
}

std::optional<Tolerance> tolerance_from(const std::vector<double>& t) {
  if (t.size() != 2) return std::nullopt;
  Tolerance tol;
  tol.max_abs = t[0];
  tol.max_frac_over = t[1];
  return tol;
}

void add_bench_options(CLI::App& cmd, BenchConfig& c, std::string& json) {
  cmd.add_option("--runs", c.runs, "timed frames")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd.add_option("--warmup", c.warmup, "untimed frames first (kernel compilation, caches)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd.add_option("--reference-runs", c.reference_runs, "timed reference frames (median and minimum)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd.add_option("--json", json, "write every setting and figure as JSON");
  cmd.add_flag("--no-reference", c.no_reference, "skip the reference frame (speed-up left null)");
}

void print_compare(const nlohmann::ordered_json& report) {
  for (const auto& [key, value] : report.items()) {
    if (key == "storage")
      print_storage(report);  // the line bench prints; the exact bytes follow, a key a line
    else if (value.is_null())
      std::printf("%s: none\n", key.c_str());
    else if (key == "bricks")
      std::printf("bricks: %zu of %zu stored\n", value["occupied"].get<size_t>(), value["total"].get<size_t>());
    else if (value.is_number_unsigned())
      std::printf("%s: %llu\n", key.c_str(), value.get<unsigned long long>());
    else if (value.is_string())
      std::printf("%s: %s\n", key.c_str(), value.get<std::string>().c_str());
    else if (value.is_boolean())
      std::printf("%s: %s\n", key.c_str(), value.get<bool>() ? "yes" : "no");
    else
      std::printf("%s: %.9g\n", key.c_str(), value.get<double>());
  }
}

nlohmann::json bench_scene(const cl::Context& ctx, const Volume& v, const RenderSettings& s, const Camera& cam,
                           const BenchConfig& config, nlohmann::json scene_json) {
  const cl::DeviceInfo& info = ctx.device();
  DeviceBackend device(ctx);
  const DeviceTimes t = time_device(device, v, s, cam, config);
  const DeviceVolume& dv = device.volume();
  const Stats &w = t.wall, &k = t.kernel, &r = t.readback, &u = t.upload;
  const unsigned long long samples = t.last.primary_samples + t.last.shadow_samples;
  const double samples_per_second = double(samples) / (w.median * 1e-3);
  const ReferenceTimes ref = time_reference(v, s, cam, config, w);

  nlohmann::json j;
  j["version"] = VOLRENDER_VERSION;
  j["device"] = info.name;
  j["platform"] = info.platform_name;
  j["device_version"] = info.version;
  j["host_threads"] = std::thread::hardware_concurrency();
  j["scene"] = std::move(scene_json);
  j["volume"] = {{"name", v.source.name}, {"dims", {v.dims.x, v.dims.y, v.dims.z}}, {"voxels", v.voxel_count()}};
  j["width"] = s.width;
  j["height"] = s.height;
  j["shadows"] = s.shadows == Shadows::rays ? "rays" : s.shadows == Shadows::volume ? "volume" : "none";
  j["runs"] = config.runs;
  j["warmup"] = config.warmup;
  j["frame_ms_median"] = w.median;
  j["frame_ms_min"] = w.min;
  j["frame_ms_max"] = w.max;
  j["kernels"] = {{"ray_march_ms_median", k.median}, {"ray_march_ms_min", k.min}, {"ray_march_ms_max", k.max},
                  {"uploads_ms_median", u.median},   {"uploads_ms_min", u.min},    {"uploads_ms_max", u.max},
                  {"readback_ms_median", r.median},  {"readback_ms_min", r.min},   {"readback_ms_max", r.max},
                  {"volume_upload_ms", dv.times().upload_ms}, {"gradient_ms", dv.times().gradient_ms},
                  {"max_norm_ms", dv.times().norm_ms}, {"macrocell_ms", dv.times().macrocell_ms},
                  {"light_volume_ms", s.shadows == Shadows::volume ? nlohmann::json(t.light_volume_ms) : nlohmann::json(nullptr)},
                  {"leap_codes_host_ms", t.leap_codes_ms},
                  {"preintegration_host_ms", s.preintegrate ? nlohmann::json(t.preintegration_ms) : nlohmann::json(nullptr)}};
  const nlohmann::ordered_json storage = storage_keys(dv);  // named: items() of a temporary would dangle
  for (const auto& [key, value] : storage.items()) j[key] = nlohmann::json(value);
  j["gradients"] = mode_name(dv.gradient_storage());
  j["density_fetch"] = mode_name(dv.density_fetch());
  j["device_type"] = info.type_name();
  j["preprocess_wall_ms"] = t.preprocess_wall_ms;
  j["warmup_wall_ms"] = t.warmup_wall_ms;
  j["samples"] = {{"primary", t.last.primary_samples}, {"shadow", t.last.shadow_samples}};
  j["samples_per_second"] = samples_per_second;
  j["reference_frame_ms"] = ref.ms;
  j["speedup_vs_reference"] = ref.speedup;
  j["reference_frame_ms_min"] = ref.min_ms;
  j["speedup_vs_reference_min"] = ref.speedup_min;
  j["reference_samples"] = ref.samples;
  return j;
}

void print_bench(const nlohmann::json& j) {
  const auto& kn = j["kernels"];
  auto num = [](const nlohmann::json& v) { return v.get<double>(); };
  const std::string shadows = j["shadows"];
  std::printf("device: %s (%s)\n", j["device"].get<std::string>().c_str(), j["platform"].get<std::string>().c_str());
  std::printf("scene: %s, %dx%d, %zu voxels, %s\n", j["volume"]["name"].get<std::string>().c_str(), j["width"].get<int>(),
              j["height"].get<int>(), j["volume"]["voxels"].get<size_t>(),
              shadows == "rays" ? "shadow rays" : shadows == "volume" ? "light volume" : "no shadows");
  std::printf("volume on device: %.1f MiB, gradients %s, densities from the %s\n",
              double(j["volume_device_bytes"].get<size_t>()) / (1024.0 * 1024.0),
              j["gradients"] == "on-the-fly" ? "on the fly" : "stored",
              j["density_fetch"] == "image" ? "3-D image" : "buffer");
  print_storage(j);
  std::printf("%-28s %10s %10s %10s\n", "per volume (once)", "ms", "", "");
  std::printf("  %-26s %10.2f\n", "upload density", num(kn["volume_upload_ms"]));
  std::printf("  %-26s %10.2f\n", "gradient kernel", num(kn["gradient_ms"]));
  std::printf("  %-26s %10.2f\n", "max-norm reduction", num(kn["max_norm_ms"]));
  std::printf("  %-26s %10.2f\n", "macrocell min/max", num(kn["macrocell_ms"]));
  if (shadows == "volume") std::printf("  %-26s %10.2f\n", "light volume", num(kn["light_volume_ms"]));
  std::printf("  %-26s %10.2f\n", "wall (incl. compile)", num(j["preprocess_wall_ms"]));
  std::printf("%-28s %10s\n", "per classifier/TF change", "ms");
  std::printf("  %-26s %10.2f\n", "leap codes (host wall)", num(kn["leap_codes_host_ms"]));
  if (!kn["preintegration_host_ms"].is_null())
    std::printf("  %-26s %10.2f\n", "pre-integration table", num(kn["preintegration_host_ms"]));
  std::printf("%-28s %10s %10s %10s\n", "per frame", "median ms", "min ms", "max ms");
  std::printf("  %-26s %10.2f %10.2f %10.2f\n", "ray march kernel", num(kn["ray_march_ms_median"]),
              num(kn["ray_march_ms_min"]), num(kn["ray_march_ms_max"]));
  std::printf("  %-26s %10.2f %10.2f %10.2f\n", "uploads (params, TF)", num(kn["uploads_ms_median"]),
              num(kn["uploads_ms_min"]), num(kn["uploads_ms_max"]));
  std::printf("  %-26s %10.2f %10.2f %10.2f\n", "readback (image, counts)", num(kn["readback_ms_median"]),
              num(kn["readback_ms_min"]), num(kn["readback_ms_max"]));
  std::printf("  %-26s %10.2f %10.2f %10.2f\n", "frame wall", num(j["frame_ms_median"]), num(j["frame_ms_min"]),
              num(j["frame_ms_max"]));
  const unsigned long long primary = j["samples"]["primary"], shadow = j["samples"]["shadow"];
  std::printf("samples: %llu primary + %llu shadow = %.1f M samples/s\n", primary, shadow,
              num(j["samples_per_second"]) * 1e-6);
  if (!j["reference_frame_ms"].is_null())
    std::printf("reference (1 thread): median %.1f ms, min %.1f ms; speed-up %.2fx (medians), %.2fx (minimums)\n",
                num(j["reference_frame_ms"]), num(j["reference_frame_ms_min"]), num(j["speedup_vs_reference"]),
                num(j["speedup_vs_reference_min"]));
}

std::vector<CheckReference> check_references() {
  std::vector<CheckReference> out;
  for (const auto& c : kScenes) {
    CheckReference r{c.name, c.flags, load_check_scene(c), Image{}};
    const Scene& sc = r.scene;
    const auto t0 = Clock::now();
    reference::ReferenceBackend ref;
    ref.prepare(sc.volume, sc.settings);
    r.image = ref.render(sc.settings, sc.camera).rgba;
    r.ms = ms_since(t0);
    // A scene that renders nothing would agree everywhere and prove nothing (the CLI test holds
    // every scene above 2 %; the thin plume covers 5 %). The opacity alone would not do: the
    // report classifier's is often 0 where it adds colour.
    size_t covered = 0;
    for (const auto& px : r.image.pixels) covered += std::max({px.x, px.y, px.z, px.w}) > 2.0f / 255.0f;
    r.coverage = double(covered) / double(std::max<size_t>(1, r.image.pixels.size()));
    out.push_back(std::move(r));
    throw_if_interrupted();
  }
  return out;
}

std::vector<CheckResult> check_device(const cl::DeviceInfo& info, const std::vector<CheckReference>& references) {
  std::vector<CheckResult> results;
  try {
    DeviceBackend device(info);
    device.renderer().set_progress_threshold(0);
    for (const CheckReference& c : references) results.push_back(check_on_device(device, c.name, c.scene, c.image));
  } catch (const Error& e) {
    if (e.exit_code() == kExitInterrupted) throw;
    // No context on this device: every scene counts as an error.
    for (size_t i = results.size(); i < references.size(); ++i) {
      CheckResult r;
      r.scene = references[i].name;
      r.status = "error";
      r.message = e.what();
      results.push_back(std::move(r));
    }
  }
  return results;
}

CheckTally tally(const std::vector<std::vector<CheckResult>>& results) {
  CheckTally t;
  for (const auto& device : results)
    for (const CheckResult& r : device) {
      ++t.total;
      if (r.status == "n/a")
        ++t.not_applicable;
      else if (r.status == "yes")
        ++t.agree;
      else
        ++t.disagree;
    }
  return t;
}

nlohmann::json check_json(const std::vector<CheckReference>& references, const std::vector<cl::DeviceInfo>& devices,
                          const std::vector<std::vector<CheckResult>>& results) {
  nlohmann::json j;
  j["all_agree"] = tally(results).disagree == 0;
  j["scenes"] = nlohmann::json::array();
  for (const CheckReference& c : references)
    j["scenes"].push_back({{"name", c.name}, {"flags", c.flags}, {"reference_ms", c.ms}, {"reference_coverage", c.coverage}});
  j["devices"] = nlohmann::json::array();
  for (size_t d = 0; d < devices.size(); ++d) {
    const auto& dev = devices[d];
    nlohmann::json rows = nlohmann::json::array();
    for (const CheckResult& r : results[d]) {
      nlohmann::json row = {{"scene", r.scene}, {"within_tolerance", r.status}};
      if (!r.message.empty()) row["message"] = r.message;
      if (r.status == "yes" || r.status == "no") {
        row["max_abs_error"] = r.diff.max_abs_error;
        row["mean_abs_error"] = r.diff.mean_abs_error;
        row["frac_over_1_255"] = r.diff.frac_over_1_255;
        row["tolerance_max_abs"] = r.tolerance.max_abs;
        row["tolerance_frac_over_1_255"] = r.tolerance.max_frac_over;
        row["frame_ms"] = r.frame_ms;
        row["density_fetch"] = r.density_fetch;
        row["gradients"] = r.gradients;
      }
      rows.push_back(row);
    }
    j["devices"].push_back({{"platform", dev.platform_name}, {"platform_version", dev.platform_version},
                            {"device", dev.name}, {"device_version", dev.version},
                            {"driver_version", dev.driver_version}, {"type", dev.type_name()},
                            {"results", rows}});
  }
  return j;
}

}  // namespace vr::app
