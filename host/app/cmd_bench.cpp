// `volrender bench`: per-kernel device times from profiling events, wall time per frame, counted
// samples per second, and the same frame through the reference for a speed-up ratio.
#include <memory>

#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "app/measure.h"
#include "app/options.h"
#include "app/render_options.h"
#include "app/scene_file.h"
#include "image/image.h"
#include "util/error.h"
#include "util/file.h"
#include "util/interrupt.h"

namespace vr::app {
namespace {

struct BenchArgs {
  VolumeOptions volume;
  DeviceOptions device;
  RenderOptions render;
  SceneFileOptions scene;
  BenchConfig config;
  std::string json;
};

}  // namespace

void add_bench_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("bench", "Time the kernels and the frame; compare with the reference");
  auto a = std::make_shared<BenchArgs>();
  add_volume_options(*cmd, a->volume);
  add_device_options(*cmd, a->device);
  add_render_options(*cmd, a->render);
  add_scene_file_options(*cmd, a->scene);
  add_bench_options(*cmd, a->config, a->json);
  cmd->callback([cmd, a] {
    install_interrupt_handler();
    apply_scene_file(*cmd, a->scene);
    if (a->device.reference()) throw InputError("bench times the OpenCL backend: drop --backend reference");
    const Scene scene = load_scene(a->volume, a->render);
    const cl::Context ctx(a->device.select());
    const nlohmann::json j = bench_scene(ctx, scene.volume, scene.settings, scene.camera, a->config,
                                         nlohmann::json::parse(cmd->config_to_str(true, false)));
    print_bench(j);
    if (!a->json.empty()) write_file_atomically(a->json, j.dump(2) + "\n");
  });
}

}  // namespace vr::app
