// volrender-mpi: `volrender render` on every rank of an MPI job (docs/mpi.md). The only code that
// includes mpi.h is here in host/mpi/; the command line is volrender's own (app/cmd_render.cpp)
// plus --distribute.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <mpi.h>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "app/run.h"
#include "cl/runtime.h"
#include "mpi/agree.h"
#include "mpi/bench.h"

namespace {

// Shares a node among its ranks before any OpenCL call: PoCL's worker threads split the node's
// cores (POCL_MAX_PTHREAD_COUNT, unless the user set it), and with several GPUs each rank takes
// GPU (local rank mod GPU count), unless VOLRENDER_PLATFORM / VOLRENDER_DEVICE or --platform /
// --device choose.
void share_node(MPI_Comm world) {
  MPI_Comm node;
  MPI_Comm_split_type(world, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int local_rank = 0, local_size = 1;
  MPI_Comm_rank(node, &local_rank);
  MPI_Comm_size(node, &local_size);
  MPI_Comm_free(&node);
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::max(1u, cores / unsigned(local_size));
  setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(threads).c_str(), 0);
  if (std::getenv("VOLRENDER_PLATFORM") || std::getenv("VOLRENDER_DEVICE")) return;
  std::vector<vr::cl::DeviceInfo> gpus;
  try {
    for (auto& d : vr::cl::list_devices())
      if (d.type & CL_DEVICE_TYPE_GPU) gpus.push_back(d);
  } catch (const std::exception&) {
    return;  // no OpenCL at all: the command reports it (exit 3) through the usual path
  }
  if (gpus.size() < 2) return;
  const auto& d = gpus[size_t(local_rank) % gpus.size()];
  setenv("VOLRENDER_PLATFORM", std::to_string(d.platform_index).c_str(), 1);
  setenv("VOLRENDER_DEVICE", std::to_string(d.device_index).c_str(), 1);
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  share_node(MPI_COMM_WORLD);
  vr::mpi::RenderGroup group(MPI_COMM_WORLD);
  // Every rank parses the same command line; rank 0 alone prints (--help, --version, bench).
  if (group.rank() != 0 && std::freopen("/dev/null", "w", stdout) == nullptr) {
    // Then freopen has closed stdout, which serves as well: this rank prints nothing there.
  }
  int code = 0;
  {
    CLI::App app{"volrender-mpi: volrender's render on every rank of an MPI job", "volrender-mpi"};
    app.set_version_flag("--version", std::string("volrender-mpi ") + VOLRENDER_VERSION);
    app.require_subcommand(1);
    CLI::App* render = vr::app::add_render_command(app, &group);
    render->add_option("--distribute", group.mode,
                       "frames: --frames / --sequence dealt round-robin to the ranks; bricks: a k-d split of the --volume file, each rank "
                       "reading and rendering one brick, composited on rank 0 (sort-last)")
        ->check(CLI::IsMember({"frames", "bricks"}))
        ->capture_default_str();
    vr::mpi::add_bench_command(app, group);
    const vr::app::Outcome outcome = group.finish(vr::app::run_command_line(app, argc, argv));
    if (group.rank() == 0 && !outcome.message.empty()) std::fprintf(stderr, "%s\n", outcome.message.c_str());
    code = outcome.exit_code;
  }
  MPI_Finalize();
  return code;
}
