// `volrender render` and `volrender compare`.
#include <cstdio>
#include <memory>

#include "app/brick_scene.h"
#include "app/commands.h"
#include "app/measure.h"
#include "app/options.h"
#include "app/render_group.h"
#include "app/render_options.h"
#include "app/scene_file.h"
#include "image/compare.h"
#include "image/image.h"
#include "image/video.h"
#include "reference/reference_backend.h"
#include "render/device_backend.h"
#include "util/error.h"
#include "util/file.h"
#include "util/interrupt.h"
#include "util/path.h"
#include "util/progress.h"
#include "volume/load.h"

namespace vr::app {
namespace {

struct SceneArgs {
  VolumeOptions volume;
  DeviceOptions device;
  RenderOptions render;
  std::string out;
  SceneFileOptions scene;
  RenderRunOptions run;  // render only: what it writes
};

void add_scene_args(CLI::App& cmd, SceneArgs& a) {
  add_volume_options(cmd, a.volume);
  add_device_options(cmd, a.device);
  add_render_options(cmd, a.render);
  add_scene_file_options(cmd, a.scene);
}

// NAME.mp4 -> NAME.png (the base of --keep-frames' numbered PNGs).
std::string png_beside(const std::string& out) { return without_extension(out) + ".png"; }

// Checks the output flags before any work: the formats by extension, video only for several
// frames, the video flags only with a video.
void check_outputs(const SceneArgs& a, const RenderGroup& group) {
  const auto codec = video_codec_for(a.run.out);
  if (codec && group.size() > 1)
    throw InputError(a.run.out + ": one video cannot be written by several processes: render numbered .png frames "
                                 "and encode them afterwards");
  if (!codec && !is_image_path(a.run.out))
    throw InputError(a.run.out + ": unknown output format '." + lower_extension(a.run.out) +
                     "' (expected .png, .pfm, .exr, .mp4 or .webm)");
  if (codec) {
    if (a.run.frames == 0 && a.run.sequence.empty())
      throw InputError(a.run.out + ": video output needs --frames N (an orbit) or --sequence FILE...");
    validate_video_options(*codec, VideoOptions{a.run.fps.value_or(24), a.run.crf});
  } else if (a.run.fps || a.run.crf || a.run.keep_frames) {
    throw InputError("--fps, --crf and --keep-frames need a video --out (.mp4 or .webm)");
  }
  if (!a.run.depth.empty() && lower_extension(a.run.depth) != "pfm")
    throw InputError(a.run.depth + ": --depth writes a one-channel .pfm (an .exr --out carries depth as its Z channel)");
}

// Renders one or more frames (a turntable when frames > 0, a time series with --sequence) on the
// chosen backend, reusing the compiled kernels across frames and the preprocessed volume across
// a turntable's. `first` is the volume of frame 0 (of a sequence: its first file). Each frame
// goes to its numbered image, or into the video. Of several processes, each renders and writes
// only the frames group.mine() gives it (images only: check_outputs refuses a video).
void render_frames(const SceneArgs& a, const Volume& first, RenderSettings s, const EncodeOptions& enc,
                   RenderGroup& group) {
  const bool turntable = a.run.frames > 0, sequence = !a.run.sequence.empty();
  const bool numbered = turntable || sequence;
  const int count = turntable ? a.run.frames : sequence ? int(a.run.sequence.size()) : 1;
  // Of several processes none shows progress: their lines would interleave.
  const ProgressMode progress_mode = a.run.quiet || group.size() > 1 ? ProgressMode::never
                                     : a.run.progress                ? ProgressMode::always
                                                                     : ProgressMode::automatic;
  // The encoder starts (and is checked) before the first frame; it is stopped and its file
  // removed if anything below throws, Ctrl-C included.
  std::unique_ptr<VideoWriter> video;
  if (video_codec_for(a.run.out))
    video = std::make_unique<VideoWriter>(a.run.out, s.width, s.height, VideoOptions{a.run.fps.value_or(24), a.run.crf});
  const float base_azimuth = s.camera.azimuth.value_or(0.0f);
  // Compiled kernels stay across frames, the prepared volume across a turntable's.
  const ChosenBackend chosen = choose_backend(a.device);
  Backend* const backend = chosen.backend.get();
  const Volume* v = &first;
  Volume loaded;  // a sequence's current file after the first
  backend->prepare(*v, s);
  // Several frames show one line for the frames, not one per frame's tiles.
  if (chosen.device) chosen.device->renderer().set_progress_mode(numbered ? ProgressMode::never : progress_mode);
  Progress progress(video ? "encoding: frame" : "frame", count, numbered ? progress_mode : ProgressMode::never);
  for (int f = 0; f < count; ++f) {
    if (!group.mine(f)) continue;
    throw_if_interrupted();
    if (turntable) {
      s.camera.azimuth = base_azimuth + a.run.orbit * float(f) / float(count);
      s.frame_index = f;
    }
    if (sequence && f > 0) {
      // The window (and VDB box) plan_sequence() chose is in a.volume: every file maps the same way.
      loaded = Volume{};  // at most two volumes in memory: the first file's and this one
      // for_render: a VDB frame's own --emission grid and colour, as load_scene() read the first's.
      loaded = load_volume_file(a.run.sequence[size_t(f)], a.volume.for_render(s).load_options());
      v = &loaded;
      backend->prepare(*v, s);
    }
    const Camera cam = make_camera(s.camera, *v, s.width, s.height);
    const Image img = backend->render(s, cam).rgba;
    throw_if_interrupted();
    if (video) {
      if (a.run.keep_frames) write_image(frame_path(png_beside(a.run.out), f), img, enc);
      video->add_frame(encode_rgb8(img, enc));
    } else {
      const std::string path = numbered ? frame_path(a.run.out, f) : a.run.out;
      write_image(path, img, enc);
      group.written.push_back(path);  // only once written: a failed write leaves the old file
    }
    if (!a.run.depth.empty()) {
      const std::string path = numbered ? frame_path(a.run.depth, f) : a.run.depth;
      write_depth_pfm(path, img);
      group.written.push_back(path);
    }
    progress.update(f + 1);
  }
  if (video) video->finish();
}

// --distribute bricks (volrender-mpi, docs/mpi.md): app/brick_scene.h prepares this process's
// brick; process 0 writes each combined frame.
void render_bricks(const SceneArgs& a, RenderGroup& group) {
  const bool turntable = a.run.frames > 0;
  const int count = turntable ? a.run.frames : 1;
  group.plan_checkpoints(1 + count);  // after the device upload, and after each frame's render
  if (!a.run.sequence.empty())
    throw InputError("--distribute bricks reads one --volume file by region (not --sequence)");
  check_outputs(a, group);
  if (video_codec_for(a.run.out)) throw InputError("--distribute bricks writes images (.png, .pfm), not a video");
  if (!a.run.depth.empty() || lower_extension(a.run.out) == "exr")
    throw InputError("--distribute bricks writes no depth yet (--depth, .exr): use .png or .pfm");
  const EncodeOptions enc = a.render.encode_options();
  BrickScene scene = prepare_bricks(a.volume, a.device, a.render, group);
  RenderSettings& s = scene.settings;
  const float base_azimuth = s.camera.azimuth.value_or(0.0f);
  for (int f = 0; f < count; ++f) {
    if (turntable) {
      s.camera.azimuth = base_azimuth + a.run.orbit * float(f) / float(count);
      s.frame_index = f;
    }
    const Image img = render_brick_frame(scene, group);
    if (group.rank() != 0) continue;
    const std::string path = turntable ? frame_path(a.run.out, f) : a.run.out;
    write_image(path, img, enc);
    group.written.push_back(path);
  }
}

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderGroup* group) {
  // Alone, the command owns its one-process group; volrender-mpi's outlives the parse.
  std::shared_ptr<RenderGroup> alone = group ? nullptr : std::make_shared<RenderGroup>();
  if (!group) group = alone.get();
  auto* cmd = app.add_subcommand("render", "Ray-cast a volume into a .png or .pfm image");
  auto a = std::make_shared<SceneArgs>();
  add_scene_args(*cmd, *a);
  add_render_run_options(*cmd, a->run);
  cmd->get_option("--out")->required();
  cmd->callback([cmd, a, group, alone] {
    install_interrupt_handler();
    group->check_mode();
    apply_scene_file(*cmd, a->scene);
    if (group->bricks()) {
      render_bricks(*a, *group);
      return;
    }
    if (!a->run.sequence.empty()) {
      // Every file is read and checked before the first frame; frame 0 is the first file.
      const SequencePlan plan = plan_sequence(a->run.sequence, a->volume.load_options());
      a->volume.volume_file = a->run.sequence.front();
      a->volume.range = plan.window ? std::vector<double>{(*plan.window)[0], (*plan.window)[1]} : std::vector<double>{};
      if (plan.index_box) a->volume.vdb_box.assign(plan.index_box->begin(), plan.index_box->end());
    }
    check_outputs(*a, *group);
    a->render.settings.depth = lower_extension(a->run.out) == "exr" || !a->run.depth.empty();
    const Scene scene = load_scene(a->volume, a->render);
    const EncodeOptions enc = a->render.encode_options();
    group->inputs_checked();
    render_frames(*a, scene.volume, scene.settings, enc, *group);
  });
  return cmd;
}

void add_compare_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("compare", "Render with the device and the reference and compare the images");
  auto a = std::make_shared<SceneArgs>();
  auto diff = std::make_shared<std::string>();
  auto tolerance = std::make_shared<std::vector<double>>();
  auto json = std::make_shared<std::string>();
  add_scene_args(*cmd, *a);
  add_compare_options(*cmd, *diff, *tolerance, json.get());
  cmd->callback([cmd, a, diff, tolerance, json] {
    install_interrupt_handler();
    apply_scene_file(*cmd, a->scene);
    const Scene scene = load_scene(a->volume, a->render);
    a->render.encode_options();  // checks the output flags (compare writes no image of the render)
    if (a->device.reference()) throw InputError("compare renders on a device and with the reference: drop --backend reference");
    const cl::Context ctx(a->device.select());
    const auto report =
        compare_backends(ctx, scene.volume, scene.settings, scene.camera, tolerance_from(*tolerance), *diff);
    print_compare(report);
    if (!json->empty()) write_file_atomically(*json, report.dump(2) + "\n");
    if (!report["within_tolerance"].get<bool>())
      throw Error(kExitOutOfTolerance, std::string("device and reference images differ beyond the tolerance") +
                                    (report["density_fetch"] == "image"
                                         ? " (densities came from a 3-D image, filtered by the device's sampler, "
                                           "which may quantise weights; --density-fetch buffer compares the "
                                           "interpolation in code)"
                                         : ""));
  });
}

}  // namespace vr::app
