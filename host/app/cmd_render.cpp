// `volrender render` and `volrender compare`.
#include <cstdio>
#include <limits>
#include <memory>

#include "app/commands.h"
#include "app/options.h"
#include "app/render_options.h"
#include "app/scene_file.h"
#include "image/compare.h"
#include "reference/backend.h"
#include "render/device_backend.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "volume/load.h"

namespace vr::app {
namespace {

// Per-mode default tolerances of `compare` on raw premultiplied RGBA (README "Accuracy").
// Trilinear: the same samples on both sides, so only float rounding differs (measured ~3e-6 on
// PoCL); no channel may be off by more than 1/255, the 8-bit display step. Nearest: a sample
// exactly between two voxels may round to either, so the difference is unbounded on a few
// pixels: bound their fraction (0.5 %) and the mean error over the image.
Tolerance default_tolerance(const RenderSettings& s) {
  if (s.interp == Interp::nearest) return {std::numeric_limits<double>::max(), kNearestMaxFracOver, kNearestMaxMean};  // NaN still fails
  return {1.0 / 255.0, 0.0, 1.0 / 255.0};
}

struct SceneArgs {
  VolumeOptions volume;
  DeviceOptions device;
  RenderOptions render;
  std::string out;
  SceneFileOptions scene;
  int frames = 0;
  float orbit = 360.0f;
  std::vector<std::string> sequence;  // render: a time series, one frame per file
};

void add_scene_args(CLI::App& cmd, SceneArgs& a) {
  add_volume_options(cmd, a.volume);
  add_device_options(cmd, a.device);
  add_render_options(cmd, a.render);
  add_scene_file_options(cmd, a.scene);
}

// NAME.png -> NAME_0007.png
std::string frame_path(const std::string& out, int frame) {
  const auto dot = out.find_last_of('.');
  const auto slash = out.find_last_of('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  char number[16];
  std::snprintf(number, sizeof(number), "_%04d", frame);
  return has_ext ? out.substr(0, dot) + number + out.substr(dot) : out + number;
}

// Renders one or more frames (a turntable when frames > 0, a time series with --sequence) on the
// chosen backend, reusing the compiled kernels across frames and the preprocessed volume across
// a turntable's. `first` is the volume of frame 0 (of a sequence: its first file).
void render_frames(const SceneArgs& a, const Volume& first, RenderSettings s, const EncodeOptions& enc) {
  const bool turntable = a.frames > 0, sequence = !a.sequence.empty();
  const bool numbered = turntable || sequence;
  const int count = turntable ? a.frames : sequence ? int(a.sequence.size()) : 1;
  const float base_azimuth = s.camera.azimuth.value_or(0.0f);
  // Compiled kernels stay across frames, the prepared volume across a turntable's.
  const std::unique_ptr<Backend> backend = make_backend(a.device);
  const Volume* v = &first;
  Volume loaded;  // a sequence's current file after the first
  backend->prepare(*v, s);
  for (int f = 0; f < count; ++f) {
    throw_if_interrupted();
    if (turntable) {
      s.camera.azimuth = base_azimuth + a.orbit * float(f) / float(count);
      s.frame_index = f;
    }
    if (sequence && f > 0) {
      // The window (and VDB box) plan_sequence() chose is in a.volume: every file maps the same way.
      loaded = Volume{};  // at most two volumes in memory: the first file's and this one
      loaded = load_volume_file(a.sequence[size_t(f)], a.volume.load_options());
      v = &loaded;
      backend->prepare(*v, s);
    }
    const Camera cam = make_camera(s.camera, *v, s.width, s.height);
    const Image img = backend->render(s, cam).rgba;
    throw_if_interrupted();
    write_image(numbered ? frame_path(a.out, f) : a.out, img, enc);
    if (numbered) {
      const int width = 40, done = (f + 1) * width / count;
      std::fprintf(stderr, "\rframes [%s%s] %d/%d", std::string(size_t(done), '#').c_str(),
                   std::string(size_t(width - done), '.').c_str(), f + 1, count);
    }
  }
  if (numbered) std::fprintf(stderr, "\n");
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Ray-cast a volume into a .png or .pfm image");
  auto a = std::make_shared<SceneArgs>();
  add_scene_args(*cmd, *a);
  cmd->add_option("--out", a->out, "output image (.png or .pfm); with --frames, NAME_0000.png ...")->required();
  cmd->add_option("--frames", a->frames, "turntable: render N frames orbiting the box centre")->check(CLI::Range(1, 100000));
  cmd->add_option("--orbit", a->orbit, "turntable: degrees turned over all frames")->capture_default_str();
  cmd->add_option("--sequence", a->sequence,
                  "time series: one frame per file, NAME_0000.png ... (all on one grid, mapped by one value window; "
                  "VDB files: read over the union of their active boxes)")
      ->excludes(cmd->get_option("--volume"))
      ->excludes(cmd->get_option("--procedural"))
      ->excludes(cmd->get_option("--frames"));
  cmd->callback([cmd, a] {
    install_interrupt_handler();
    apply_scene_file(*cmd, a->scene);
    if (!a->sequence.empty()) {
      // Every file is read and checked before the first frame; frame 0 is the first file.
      const SequencePlan plan = plan_sequence(a->sequence, a->volume.load_options());
      a->volume.volume_file = a->sequence.front();
      a->volume.range = plan.window ? std::vector<double>{(*plan.window)[0], (*plan.window)[1]} : std::vector<double>{};
      if (plan.index_box) a->volume.vdb_box.assign(plan.index_box->begin(), plan.index_box->end());
    }
    const Scene scene = load_scene(a->volume, a->render);
    render_frames(*a, scene.volume, scene.settings, a->render.encode_options());
  });
}

void add_compare_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("compare", "Render with the device and the reference and compare the images");
  auto a = std::make_shared<SceneArgs>();
  auto diff = std::make_shared<std::string>();
  auto tolerance = std::make_shared<std::vector<double>>();
  add_scene_args(*cmd, *a);
  cmd->add_option("--diff", *diff, "write a difference heat map PNG (full scale 4/255)");
  cmd->add_option("--tolerance", *tolerance, "MAX_ABS,MAX_FRAC_OVER_1_255 (default per mode, see README)")
      ->delimiter(',')
      ->expected(2);
  cmd->callback([cmd, a, diff, tolerance] {
    install_interrupt_handler();
    apply_scene_file(*cmd, a->scene);
    const Scene scene = load_scene(a->volume, a->render);
    const Volume& v = scene.volume;
    const RenderSettings& s = scene.settings;
    const Camera& cam = scene.camera;
    a->render.encode_options();  // checks the output flags (compare writes no image of the render)
    if (a->device.reference()) throw InputError("compare renders on a device and with the reference: drop --backend reference");
    DeviceBackend device(a->device.select());
    device.prepare(v, s);
    const Image dev = device.render(s, cam).rgba;
    reference::ReferenceBackend reference;
    reference.prepare(v, s);
    const Image ref = reference.render(s, cam).rgba;
    const DeviceVolume& dv = device.volume();
    const cl::DeviceInfo& info = device.context().device();
    const bool image_fetch = dv.density_fetch() == DensityFetch::image;
    throw_if_interrupted();
    const ImageDiff d = compare_images(ref, dev);
    const Tolerance tol = tolerance->size() == 2 ? Tolerance{(*tolerance)[0], (*tolerance)[1]} : default_tolerance(s);
    if (!diff->empty()) write_diff_heatmap(*diff, d, 4.0 / 255.0);
    const bool ok = within(d, tol);
    std::printf("device: %s (%s)\n", info.name.c_str(), info.platform_name.c_str());
    std::printf("density_fetch: %s\ngradients: %s\n", mode_name(dv.density_fetch()), mode_name(dv.gradient_storage()));
    std::printf("max_abs_error: %.9g\nmean_abs_error: %.9g\nmax_alpha_error: %.9g\nmean_alpha_error: %.9g\n"
                "frac_over_1_255: %.9g\n",
                d.max_abs_error, d.mean_abs_error, d.max_alpha_error, d.mean_alpha_error, d.frac_over_1_255);
    std::printf("tolerance_max_abs: %.9g\ntolerance_frac_over_1_255: %.9g\ntolerance_mean_abs: %.9g\n", tol.max_abs,
                tol.max_frac_over, tol.max_mean);
    std::printf("within_tolerance: %s\n", ok ? "yes" : "no");
    if (!ok)
      throw Error(kExitFailure, std::string("device and reference images differ beyond the tolerance") +
                                    (image_fetch ? " (densities came from a 3-D image, filtered by the device's sampler, "
                                                   "which may quantise weights; --density-fetch buffer compares the "
                                                   "interpolation in code)"
                                                 : ""));
  });
}

}  // namespace vr::app
