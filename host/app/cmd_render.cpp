// `volrender render` and `volrender compare`.
#include <cstdio>
#include <memory>

#include "app/commands.h"
#include "app/options.h"
#include "app/render_options.h"
#include "image/compare.h"
#include "render/frame.h"
#include "util/error.h"
#include "util/interrupt.h"

namespace vr::app {
namespace {

// Per-mode default tolerances of `compare` (README "Accuracy"). Trilinear: the same samples on
// both sides, so only float rounding differs (measured ~3e-6 on PoCL); no channel may be off by
// more than 1/255, the 8-bit display step. Nearest: a sample exactly between two voxels may
// round to either, so the difference is unbounded on a few pixels: bound their fraction.
Tolerance default_tolerance(const RenderSettings& s) {
  if (s.interp == Interp::nearest) return {1.0, 0.005};
  return {1.0 / 255.0, 0.0};
}

struct SceneArgs {
  VolumeOptions volume;
  DeviceOptions device;
  RenderOptions render;
  std::string out;
};

void add_scene_args(CLI::App& cmd, SceneArgs& a) {
  add_volume_options(cmd, a.volume);
  add_device_options(cmd, a.device);
  add_render_options(cmd, a.render);
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Ray-cast a volume into a .png or .pfm image");
  auto a = std::make_shared<SceneArgs>();
  add_scene_args(*cmd, *a);
  cmd->add_option("--out", a->out, "output image (.png or .pfm)")->required();
  cmd->callback([a] {
    install_interrupt_handler();
    const Volume v = a->volume.load();
    const RenderSettings s = a->render.resolve();
    const EncodeOptions enc = a->render.encode_options();
    const Camera cam = make_camera(s.camera, v, s.width, s.height);
    validate(s, v);
    Image img;
    if (a->device.backend_kind() == Backend::reference) {
      img = render_frame_reference(v, s, cam);
    } else {
      const cl::Context ctx(a->device.select());
      img = render_frame_device(ctx, v, s, cam);
    }
    throw_if_interrupted();
    write_image(a->out, img, enc);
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
  cmd->callback([a, diff, tolerance] {
    install_interrupt_handler();
    const Volume v = a->volume.load();
    const RenderSettings s = a->render.resolve();
    const EncodeOptions enc = a->render.encode_options();
    const Camera cam = make_camera(s.camera, v, s.width, s.height);
    validate(s, v);
    const cl::DeviceInfo info = a->device.select();
    const cl::Context ctx(info);
    const Image dev = render_frame_device(ctx, v, s, cam);
    const Image ref = render_frame_reference(v, s, cam);
    throw_if_interrupted();
    const ImageDiff d = compare_images(ref, dev, enc.background);
    const Tolerance tol = tolerance->size() == 2 ? Tolerance{(*tolerance)[0], (*tolerance)[1]} : default_tolerance(s);
    if (!diff->empty()) write_diff_heatmap(*diff, d, 4.0 / 255.0);
    const bool ok = within(d, tol);
    std::printf("device: %s (%s)\n", info.name.c_str(), info.platform_name.c_str());
    std::printf("max_abs_error: %.9g\nmean_abs_error: %.9g\nfrac_over_1_255: %.9g\n", d.max_abs_error, d.mean_abs_error,
                d.frac_over_1_255);
    std::printf("tolerance_max_abs: %.9g\ntolerance_frac_over_1_255: %.9g\n", tol.max_abs, tol.max_frac_over);
    std::printf("within_tolerance: %s\n", ok ? "yes" : "no");
    if (!ok) throw Error(kExitFailure, "device and reference images differ beyond the tolerance");
  });
}

}  // namespace vr::app
