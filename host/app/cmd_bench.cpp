// `volrender bench`: per-kernel device times from profiling events, wall time per frame, counted
// samples per second, and the same frame through the reference for a speed-up ratio.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/options.h"
#include "app/render_options.h"
#include "app/scene_file.h"
#include "image/image.h"
#include "reference/backend.h"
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

struct BenchArgs {
  VolumeOptions volume;
  DeviceOptions device;
  RenderOptions render;
  SceneFileOptions scene;
  int runs = 10, warmup = 2, reference_runs = 3;
  std::string json;
  bool no_reference = false;
};

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Time the kernels and the frame; compare with the reference");
  auto a = std::make_shared<BenchArgs>();
  add_volume_options(*cmd, a->volume);
  add_device_options(*cmd, a->device);
  add_render_options(*cmd, a->render);
  add_scene_file_options(*cmd, a->scene);
  cmd->add_option("--runs", a->runs, "timed frames")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--warmup", a->warmup, "untimed frames first (kernel compilation, caches)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--reference-runs", a->reference_runs, "timed reference frames (median and minimum)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--json", a->json, "write every setting and figure as JSON");
  cmd->add_flag("--no-reference", a->no_reference, "skip the reference frame (speed-up left null)");
  cmd->callback([cmd, a] {
    install_interrupt_handler();
    apply_scene_file(*cmd, a->scene);
    if (a->device.reference()) throw InputError("bench times the OpenCL backend: drop --backend reference");
    const Scene scene = load_scene(a->volume, a->render);
    const Volume& v = scene.volume;
    const RenderSettings& s = scene.settings;
    const Camera& cam = scene.camera;
    DeviceBackend device(a->device.select());
    const cl::DeviceInfo& info = device.context().device();

    // Per-volume work, once: upload, gradients, max norm.
    const auto t_pre = Clock::now();
    device.prepare(v, s);
    const double preprocess_wall_ms = ms_since(t_pre);
    const DeviceVolume& dv = device.volume();
    DeviceRenderer& renderer = device.renderer();
    renderer.set_progress_threshold(0);
    const auto t_compile = Clock::now();
    double light_volume_ms = 0, leap_codes_ms = 0;  // made by the first frame, reused by the others
    for (int i = 0; i < std::max(a->warmup, 1); ++i) {
      device.render(s, cam);  // the first one compiles
      light_volume_ms += renderer.last_times().light_volume_ms;
      leap_codes_ms += renderer.last_times().leap_codes_ms;
    }
    const double warmup_wall_ms = ms_since(t_compile);

    std::vector<double> wall, kernel, readback, upload;
    FrameTimes last;
    for (int i = 0; i < a->runs; ++i) {
      throw_if_interrupted();
      const auto t0 = Clock::now();
      device.render(s, cam);
      wall.push_back(ms_since(t0));
      last = renderer.last_times();
      kernel.push_back(last.kernel_ms);
      readback.push_back(last.readback_ms);
      upload.push_back(last.upload_ms);
    }
    const Stats w = stats(wall), k = stats(kernel), r = stats(readback), u = stats(upload);
    const unsigned long long samples = last.primary_samples + last.shadow_samples;
    const double samples_per_second = double(samples) / (w.median * 1e-3);

    // The same frame through the scalar reference, on one thread.
    // Median over --reference-runs frames against the device median, and minimum against
    // minimum: on a shared machine the minimums are the steadier pair.
    nlohmann::json reference_ms = nullptr, reference_min_ms = nullptr, speedup = nullptr, speedup_min = nullptr,
                   reference_samples = nullptr;
    if (!a->no_reference) {
      reference::ReferenceBackend reference;
      const auto t0 = Clock::now();
      reference.prepare(v, s);
      const double ref_pre = ms_since(t0);
      std::vector<double> ref_times;
      SampleTotals counts;
      for (int i = 0; i < a->reference_runs; ++i) {
        throw_if_interrupted();
        const auto t1 = Clock::now();
        counts = reference.render(s, cam).samples;
        ref_times.push_back(ms_since(t1));
      }
      const Stats ref = stats(ref_times);
      reference_ms = ref.median;
      reference_min_ms = ref.min;
      speedup = ref.median / w.median;
      speedup_min = ref.min / w.min;
      reference_samples = {{"primary", counts.primary}, {"shadow", counts.shadow}, {"preprocess_ms", ref_pre},
                           {"runs", a->reference_runs}};
    }

    std::printf("device: %s (%s)\n", info.name.c_str(), info.platform_name.c_str());
    const bool on_the_fly = dv.gradient_storage() == GradientStorage::on_the_fly;
    std::printf("scene: %s, %dx%d, %zu voxels, %s\n", v.source.name.c_str(), s.width, s.height, v.voxel_count(),
                s.shadows == Shadows::rays     ? "shadow rays"
                : s.shadows == Shadows::volume ? "light volume"
                                               : "no shadows");
    const bool image = dv.density_fetch() == DensityFetch::image;
    std::printf("volume on device: %.1f MiB, gradients %s, densities from the %s\n",
                double(dv.device_bytes()) / (1024.0 * 1024.0), on_the_fly ? "on the fly" : "stored",
                image ? "3-D image" : "buffer");
    std::printf("%-28s %10s %10s %10s\n", "per volume (once)", "ms", "", "");
    std::printf("  %-26s %10.2f\n", "upload density", dv.times().upload_ms);
    std::printf("  %-26s %10.2f\n", "gradient kernel", dv.times().gradient_ms);
    std::printf("  %-26s %10.2f\n", "max-norm reduction", dv.times().norm_ms);
    std::printf("  %-26s %10.2f\n", "macrocell min/max", dv.times().macrocell_ms);
    if (s.shadows == Shadows::volume) std::printf("  %-26s %10.2f\n", "light volume", light_volume_ms);
    std::printf("  %-26s %10.2f\n", "wall (incl. compile)", preprocess_wall_ms);
    std::printf("%-28s %10s\n", "per classifier/TF change", "ms");
    std::printf("  %-26s %10.2f\n", "leap codes (host wall)", leap_codes_ms);
    std::printf("%-28s %10s %10s %10s\n", "per frame", "median ms", "min ms", "max ms");
    std::printf("  %-26s %10.2f %10.2f %10.2f\n", "ray march kernel", k.median, k.min, k.max);
    std::printf("  %-26s %10.2f %10.2f %10.2f\n", "uploads (params, TF)", u.median, u.min, u.max);
    std::printf("  %-26s %10.2f %10.2f %10.2f\n", "readback (image, counts)", r.median, r.min, r.max);
    std::printf("  %-26s %10.2f %10.2f %10.2f\n", "frame wall", w.median, w.min, w.max);
    std::printf("samples: %llu primary + %llu shadow = %.1f M samples/s\n", last.primary_samples, last.shadow_samples,
                samples_per_second * 1e-6);
    if (!a->no_reference)
      std::printf("reference (1 thread): median %.1f ms, min %.1f ms; speed-up %.2fx (medians), %.2fx (minimums)\n",
                  reference_ms.get<double>(), reference_min_ms.get<double>(), speedup.get<double>(),
                  speedup_min.get<double>());

    if (!a->json.empty()) {
      nlohmann::json j;
      j["version"] = VOLRENDER_VERSION;
      j["device"] = info.name;
      j["platform"] = info.platform_name;
      j["device_version"] = info.version;
      j["host_threads"] = std::thread::hardware_concurrency();
      j["scene"] = nlohmann::json::parse(cmd->config_to_str(true, false));
      j["volume"] = {{"name", v.source.name}, {"dims", {v.dims.x, v.dims.y, v.dims.z}}, {"voxels", v.voxel_count()}};
      j["runs"] = a->runs;
      j["warmup"] = a->warmup;
      j["frame_ms_median"] = w.median;
      j["frame_ms_min"] = w.min;
      j["frame_ms_max"] = w.max;
      j["kernels"] = {{"ray_march_ms_median", k.median}, {"ray_march_ms_min", k.min},
                      {"uploads_ms_median", u.median},   {"readback_ms_median", r.median},
                      {"volume_upload_ms", dv.times().upload_ms}, {"gradient_ms", dv.times().gradient_ms},
                      {"max_norm_ms", dv.times().norm_ms}, {"macrocell_ms", dv.times().macrocell_ms},
                      {"light_volume_ms", s.shadows == Shadows::volume ? nlohmann::json(light_volume_ms) : nlohmann::json(nullptr)},
                      {"leap_codes_host_ms", leap_codes_ms}};
      j["volume_device_bytes"] = dv.device_bytes();
      j["gradients"] = mode_name(dv.gradient_storage());
      j["density_fetch"] = mode_name(dv.density_fetch());
      j["device_type"] = info.type_name();
      j["preprocess_wall_ms"] = preprocess_wall_ms;
      j["warmup_wall_ms"] = warmup_wall_ms;
      j["samples"] = {{"primary", last.primary_samples}, {"shadow", last.shadow_samples}};
      j["samples_per_second"] = samples_per_second;
      j["reference_frame_ms"] = reference_ms;
      j["speedup_vs_reference"] = speedup;
      j["reference_frame_ms_min"] = reference_min_ms;
      j["speedup_vs_reference_min"] = speedup_min;
      j["reference_samples"] = reference_samples;
      write_file_atomically(a->json, j.dump(2) + "\n");
    }
  });
}

}  // namespace vr::app
