// `volrender-mpi bench`: what sort-last rendering costs. --distribute frames (the default): every
// rank renders the whole scene as a stand-in layer, then the layers are composited by binary
// swap and by direct send. --distribute bricks: every rank reads, uploads and renders its brick
// as `render --distribute bricks` does and the layers are combined. Rank 0 prints per-rank
// render time, composite time and bytes sent (with bricks also each rank's device bytes).
#pragma once
#include <CLI/CLI.hpp>

#include "mpi/agree.h"

namespace vr::mpi {

void add_bench_command(CLI::App& app, RenderGroup& group);

}  // namespace vr::mpi
