// `volrender render` and `volrender compare`.
#include <cstdio>
#include <memory>

#include "app/commands.h"
#include "app/measure.h"
#include "app/options.h"
#include "app/render_options.h"
#include "app/scene_file.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "volume/load.h"

namespace vr::app {
namespace {

struct SceneArgs {
  VolumeOptions volume;
  DeviceOptions device;
  RenderOptions render;
  SceneFileOptions scene;
  RenderRunOptions run;  // render only
};

void add_scene_args(CLI::App& cmd, SceneArgs& a) {
  add_volume_options(cmd, a.volume);
  add_device_options(cmd, a.device);
  add_render_options(cmd, a.render);
  add_scene_file_options(cmd, a.scene);
}

// Renders one or more frames (a turntable when frames > 0, a time series with --sequence) on the
// chosen backend, reusing the compiled kernels across frames and the preprocessed volume across
// a turntable's. `first` is the volume of frame 0 (of a sequence: its first file).
void render_frames(const SceneArgs& a, const Volume& first, RenderSettings s, const EncodeOptions& enc) {
  const bool turntable = a.run.frames > 0, sequence = !a.run.sequence.empty();
  const bool numbered = turntable || sequence;
  const int count = turntable ? a.run.frames : sequence ? int(a.run.sequence.size()) : 1;
  const float base_azimuth = s.camera.azimuth.value_or(0.0f);
  // Compiled kernels stay across frames, the prepared volume across a turntable's.
  const std::unique_ptr<Backend> backend = make_backend(a.device);
  const Volume* v = &first;
  Volume loaded;  // a sequence's current file after the first
  backend->prepare(*v, s);
  for (int f = 0; f < count; ++f) {
    throw_if_interrupted();
    if (turntable) {
      s.camera.azimuth = base_azimuth + a.run.orbit * float(f) / float(count);
      s.frame_index = f;
    }
    if (sequence && f > 0) {
      // The window sequence_window() chose is in a.volume.range: every file maps the same way.
      loaded = Volume{};  // at most two volumes in memory: the first file's and this one
      loaded = load_volume_file(a.run.sequence[size_t(f)], a.volume.load_options());
      v = &loaded;
      backend->prepare(*v, s);
    }
    const Camera cam = make_camera(s.camera, *v, s.width, s.height);
    const Image img = backend->render(s, cam).rgba;
    throw_if_interrupted();
    write_image(numbered ? frame_path(a.run.out, f) : a.run.out, img, enc);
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
  add_render_run_options(*cmd, a->run);
  cmd->get_option("--out")->required();
  cmd->callback([cmd, a] {
    install_interrupt_handler();
    apply_scene_file(*cmd, a->scene);
    if (!a->run.sequence.empty()) {
      // Every file is read and checked before the first frame; frame 0 is the first file.
      const auto window = sequence_window(a->run.sequence, a->volume.load_options());
      a->volume.volume_file = a->run.sequence.front();
      a->volume.range = window ? std::vector<double>{(*window)[0], (*window)[1]} : std::vector<double>{};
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
  add_compare_options(*cmd, *diff, *tolerance);
  cmd->callback([cmd, a, diff, tolerance] {
    install_interrupt_handler();
    apply_scene_file(*cmd, a->scene);
    const Scene scene = load_scene(a->volume, a->render);
    a->render.encode_options();  // checks the output flags (compare writes no image of the render)
    if (a->device.reference()) throw InputError("compare renders on a device and with the reference: drop --backend reference");
    const cl::Context ctx(a->device.select());
    const auto report =
        compare_backends(ctx, scene.volume, scene.settings, scene.camera, tolerance_from(*tolerance), *diff);
    print_compare(report);
    if (!report["within_tolerance"].get<bool>())
      throw Error(kExitFailure, std::string("device and reference images differ beyond the tolerance") +
                                    (report["density_fetch"] == "image"
                                         ? " (densities came from a 3-D image, filtered by the device's sampler, "
                                           "which may quantise weights; --density-fetch buffer compares the "
                                           "interpolation in code)"
                                         : ""));
  });
}

}  // namespace vr::app
