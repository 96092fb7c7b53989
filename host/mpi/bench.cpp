#include "mpi/bench.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <numeric>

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

}  // namespace

void add_bench_command(CLI::App& app, RenderGroup& group) {
  auto* cmd = app.add_subcommand("bench", "Time a render on every rank and the sort-last compositing of the layers");
  auto a = std::make_shared<BenchArgs>();
  app::add_volume_options(*cmd, a->volume);
  app::add_device_options(*cmd, a->device);
  app::add_render_options(*cmd, a->render);
  cmd->add_option("--repeat", a->repeat, "timed repetitions (medians are printed)")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->callback([a, &group] {
    const app::Scene scene = app::load_scene(a->volume, a->render);
    const std::unique_ptr<Backend> backend = app::make_backend(a->device);
    backend->prepare(scene.volume, scene.settings);
    const Image layer = backend->render(scene.settings, scene.camera).rgba;  // warm-up: kernels compiled
    group.inputs_checked();
    std::vector<int> order(size_t(group.size()));
    std::iota(order.begin(), order.end(), 0);
    std::vector<double> render_ms, swap_ms, direct_ms;
    CompositeStats stats;
    for (int i = 0; i < a->repeat; ++i) {
      const double t0 = MPI_Wtime();
      const Image img = backend->render(scene.settings, scene.camera).rgba;
      render_ms.push_back(1e3 * (MPI_Wtime() - t0));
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
