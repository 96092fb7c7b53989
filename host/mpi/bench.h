// `volrender-mpi bench`: what sort-last compositing costs at a frame size. Every rank renders
// the scene (the whole volume: bricks are not implemented yet, so the layer stands in for a
// brick's render of the same size), then the layers are composited by binary swap and by direct
// send; rank 0 prints per-rank render time, composite time and bytes sent.
#pragma once
#include <CLI/CLI.hpp>

#include "mpi/agree.h"

namespace vr::mpi {

void add_bench_command(CLI::App& app, RenderGroup& group);

}  // namespace vr::mpi
