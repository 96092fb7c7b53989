// `volrender check`: the device-agreement report. A fixed set of small scenes that together take
// every kernel path (both interpolations and compositing orders, shadow rays and the light
// volume, the report classifier and a TF, every blend mode, orthographic, jitter, clipping,
// on-the-fly gradients, densities from a 3-D image) is rendered on every device of every
// OpenCL platform and with the reference, and each image is compared with the reference's by
// `compare`'s own metrics and tolerances. What a user runs on a new machine or driver.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/options.h"
#include "app/render_options.h"
#include "image/compare.h"
#include "reference/reference_backend.h"
#include "render/device_backend.h"
#include "util/error.h"
#include "util/file.h"
#include "util/interrupt.h"

namespace vr::app {
namespace {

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

struct Result {
  std::string scene;
  std::string status;  // "yes", "no", "error", "n/a"
  std::string message;  // an error's text, or why the scene does not apply
  ImageDiff diff;
  Tolerance tolerance;
  double frame_ms = 0;
  std::string density_fetch, gradients;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// One scene on one device: a warm-up frame (it compiles the kernels), then the timed one.
Result check_on_device(DeviceBackend& device, const CheckScene& c, const Scene& scene, const Image& reference) {
  Result r;
  r.scene = c.name;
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
    const auto t0 = std::chrono::steady_clock::now();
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

std::string device_label(const cl::DeviceInfo& d) { return d.platform_name + ": " + d.name; }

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
    std::vector<Scene> scenes;
    std::vector<Image> references;
    std::vector<double> reference_ms, coverage;
    for (const auto& c : kScenes) {
      scenes.push_back(load_check_scene(c));
      const Scene& sc = scenes.back();
      const auto t0 = std::chrono::steady_clock::now();
      reference::ReferenceBackend ref;
      ref.prepare(sc.volume, sc.settings);
      references.push_back(ref.render(sc.settings, sc.camera).rgba);
      reference_ms.push_back(ms_since(t0));
      // The fraction of pixels the volume shows in (a colour channel or the opacity above 2/255;
      // the report classifier's opacity is often 0 where it adds colour): a scene that renders
      // nothing would agree everywhere and prove nothing (the CLI test holds every scene above 2 %; the thin plume covers 5 %).
      size_t covered = 0;
      for (const auto& px : references.back().pixels)
        covered += std::max({px.x, px.y, px.z, px.w}) > 2.0f / 255.0f;
      coverage.push_back(double(covered) / double(std::max<size_t>(1, references.back().pixels.size())));
      throw_if_interrupted();
    }

    std::printf("%-44s %-20s %-13s %-11s %-13s %-6s %9s\n", "device", "scene", "max_abs_error", "frac>1/255",
                "tolerance", "agree", "frame_ms");
    std::vector<std::vector<Result>> results(devices.size());
    size_t disagree = 0, not_applicable = 0, total = 0;
    for (size_t d = 0; d < devices.size(); ++d) {
      const std::string label = device_label(devices[d]);
      try {
        DeviceBackend device(devices[d]);
        device.renderer().set_progress_threshold(0);
        for (size_t i = 0; i < scenes.size(); ++i)
          results[d].push_back(check_on_device(device, kScenes[i], scenes[i], references[i]));
      } catch (const Error& e) {
        if (e.exit_code() == kExitInterrupted) throw;
        // No context on this device: every scene counts as an error.
        for (size_t i = results[d].size(); i < scenes.size(); ++i) {
          Result r;
          r.scene = kScenes[i].name;
          r.status = "error";
          r.message = e.what();
          results[d].push_back(std::move(r));
        }
      }
      for (const Result& r : results[d]) {
        ++total;
        if (r.status == "n/a") {
          ++not_applicable;
          std::printf("%-44.44s %-20s %-13s %-11s %-13s %-6s %9s  (%s)\n", label.c_str(), r.scene.c_str(), "-", "-", "-",
                      "n/a", "-", r.message.c_str());
        } else if (r.status == "error") {
          ++disagree;
          std::printf("%-44.44s %-20s %-13s %-11s %-13s %-6s %9s  (%s)\n", label.c_str(), r.scene.c_str(), "-", "-", "-",
                      "error", "-", r.message.c_str());
        } else {
          disagree += r.status != "yes";
          char tol[32];
          std::snprintf(tol, sizeof(tol), "%.3g/%.3g", r.tolerance.max_abs, r.tolerance.max_frac_over);
          std::printf("%-44.44s %-20s %-13.3g %-11.3g %-13s %-6s %9.2f\n", label.c_str(), r.scene.c_str(),
                      r.diff.max_abs_error, r.diff.frac_over_1_255, tol, r.status.c_str(), r.frame_ms);
        }
      }
    }
    for (size_t i = 0; i < scenes.size(); ++i)
      std::printf("%-44s %-20s %-13s %-11s %-13s %-6s %9.2f\n", "reference (scalar C++, 1 thread)", kScenes[i].name, "0",
                  "0", "-", "-", reference_ms[i]);
    const bool ok = disagree == 0;
    std::printf("check: %zu device(s) x %zu scenes: %zu agree with the reference, %zu disagree or failed, %zu n/a\n",
                devices.size(), scenes.size(), total - disagree - not_applicable, disagree, not_applicable);

    if (!json->empty()) {
      nlohmann::json j;
      j["all_agree"] = ok;
      j["scenes"] = nlohmann::json::array();
      for (size_t i = 0; i < scenes.size(); ++i)
        j["scenes"].push_back({{"name", kScenes[i].name}, {"flags", kScenes[i].flags}, {"reference_ms", reference_ms[i]},
                                  {"reference_coverage", coverage[i]}});
      j["devices"] = nlohmann::json::array();
      for (size_t d = 0; d < devices.size(); ++d) {
        const auto& dev = devices[d];
        nlohmann::json rows = nlohmann::json::array();
        for (const Result& r : results[d]) {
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
      write_file_atomically(*json, j.dump(2) + "\n");
    }
    if (!ok)
      throw Error(kExitOutOfTolerance, std::to_string(disagree) + " device x scene result(s) disagree with the reference or failed");
  });
}

}  // namespace vr::app
