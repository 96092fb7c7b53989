#include "mpi/bench.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <numeric>

#include "app/brick_scene.h"
#include "app/options.h"
#include "app/render_options.h"
#include "mpi/compositor.h"

namespace vr::mpi {
namespace {

struct BenchArgs {
  app::VolumeOptions volume;
  app::DeviceOptions device;
  app::RenderOptions render;
  int repeat = 3;
};

// Medians over the repeats, one row per rank.
struct Row {
  double render_ms = 0, swap_ms = 0, direct_ms = 0, swap_bytes = 0;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// --distribute bricks: per rank its brick (owned and read voxels, device bytes of its volume),
// the render of its layer, the combining (binary swap, or the projections' reduction) and the
// bytes it sent; medians over the repeats.
void bench_bricks(const BenchArgs& a, RenderGroup& group) {
  group.plan_checkpoints(1 + 1 + a.repeat);  // the upload, the warm-up frame, each timed frame
  app::BrickScene scene = app::prepare_bricks(a.volume, a.device, a.render, group);
  app::render_brick_frame(scene, group);  // warm-up: kernels compiled
  std::vector<double> render_ms, combine_ms;
  for (int i = 0; i < a.repeat; ++i) {
    double layer_ms = 0;
    MPI_Barrier(MPI_COMM_WORLD);
    app::render_brick_frame(scene, group, &layer_ms);
    render_ms.push_back(layer_ms);
    combine_ms.push_back(1e3 * group.last_combine_seconds);
  }
  const VoxelBox owned = scene.bricks.owned[size_t(group.rank())];
  const glm::ivec3 od = owned.hi - owned.lo, rd = scene.brick.dims;
  const double mine[6] = {median(render_ms), median(combine_ms), double(group.last_combine_bytes),
                          double(scene.backend->volume().device_bytes()), double(od.x) * od.y * od.z,
                          double(rd.x) * rd.y * rd.z};
  std::vector<double> all(size_t(6 * group.size()));
  MPI_Gather(mine, 6, MPI_DOUBLE, all.data(), 6, MPI_DOUBLE, 0, MPI_COMM_WORLD);
  if (group.rank() != 0) return;
  const glm::ivec3 n = scene.whole.dims;
  std::printf("ranks: %d\nvolume: %dx%dx%d (%.0f cells)\nimage: %dx%d\nbackend: %s\n", group.size(), n.x, n.y, n.z,
              double(n.x - 1) * (n.y - 1) * (n.z - 1), scene.settings.width, scene.settings.height,
              scene.backend->description().c_str());
  std::printf("rank  owned_cells  read_voxels  device_bytes  render_ms  composite_ms  bytes_sent\n");
  for (int r = 0; r < group.size(); ++r) {
    const double* row = &all[size_t(6 * r)];
    std::printf("%4d  %11.0f  %11.0f  %12.0f  %9.2f  %12.2f  %10.0f\n", r, row[4], row[5], row[3], row[0], row[1],
                row[2]);
  }
}

}  // namespace

void add_bench_command(CLI::App& app, RenderGroup& group) {
  auto* cmd = app.add_subcommand("bench", "Time a render on every rank and the sort-last compositing of the layers");
  auto a = std::make_shared<BenchArgs>();
  app::add_volume_options(*cmd, a->volume);
  app::add_device_options(*cmd, a->device);
  app::add_render_options(*cmd, a->render);
  cmd->add_option("--repeat", a->repeat, "timed repetitions (medians are printed)")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--distribute", group.mode,
                  "frames: every rank renders the whole volume (a layer of the frame's size); bricks: each rank "
                  "reads and renders its brick, as render --distribute bricks")
      ->check(CLI::IsMember({"frames", "bricks"}))
      ->capture_default_str();
  cmd->callback([a, &group] {
    if (group.bricks()) return bench_bricks(*a, group);
    const app::Scene scene = app::load_scene(a->volume, a->render);
    const std::unique_ptr<Backend> backend = app::make_backend(a->device);
    backend->prepare(scene.volume, scene.settings);
    const Image layer = backend->render(scene.settings, scene.camera).rgba;  // warm-up: kernels compiled
    // One checkpoint after each timed render: a rank whose render fails then ends the others
    // there, not in the compositing (where they would wait for it for ever).
    group.plan_checkpoints(a->repeat);
    group.inputs_checked();
    std::vector<int> order(size_t(group.size()));
    std::iota(order.begin(), order.end(), 0);
    std::vector<double> render_ms, swap_ms, direct_ms;
    CompositeStats stats;
    for (int i = 0; i < a->repeat; ++i) {
      const double t0 = MPI_Wtime();
      const Image img = backend->render(scene.settings, scene.camera).rgba;
      render_ms.push_back(1e3 * (MPI_Wtime() - t0));
      group.checkpoint();
      MPI_Barrier(MPI_COMM_WORLD);  // composite times start together
      composite_binary_swap(MPI_COMM_WORLD, img, order, &stats);
      swap_ms.push_back(1e3 * stats.seconds);
      MPI_Barrier(MPI_COMM_WORLD);
      const double t1 = MPI_Wtime();
      composite_direct_send(MPI_COMM_WORLD, img, order);
      direct_ms.push_back(1e3 * (MPI_Wtime() - t1));
    }
    const double mine[4] = {median(render_ms), median(swap_ms), median(direct_ms), double(stats.bytes_sent)};
    std::vector<double> all(size_t(4 * group.size()));
    MPI_Gather(mine, 4, MPI_DOUBLE, all.data(), 4, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    if (group.rank() != 0) return;
    std::printf("ranks: %d\nimage: %dx%d (%zu bytes of float RGBA)\nbackend: %s\n", group.size(), layer.width,
                layer.height, layer.pixels.size() * sizeof(glm::vec4), backend->description().c_str());
    std::printf("rank  render_ms  binary_swap_ms  direct_send_ms  swap_bytes_sent\n");
    for (int r = 0; r < group.size(); ++r) {
      const double* row = &all[size_t(4 * r)];
      std::printf("%4d  %9.2f  %14.2f  %14.2f  %15.0f\n", r, row[0], row[1], row[2], row[3]);
    }
  });
}

}  // namespace vr::mpi
