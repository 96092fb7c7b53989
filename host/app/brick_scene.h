// Sort-last bricks (volrender-mpi --distribute bricks, docs/mpi.md), the part that needs no MPI:
// each process reads, prepares and renders only its brick of a --volume file (plus ghost
// layers, distribute/kd_bricks.h); the RenderGroup's collective steps (app/render_group.h) give the
// whole volume's value window and largest gradient norm and combine the frames' layers.
#pragma once
#include <memory>

#include "app/options.h"
#include "app/render_group.h"
#include "app/render_options.h"
#include "render/device_backend.h"
#include "distribute/kd_bricks.h"

namespace vr::app {

struct BrickScene {
  KdBricks bricks;
  Volume brick;  // this process's region (Volume::brick_of set)
  Volume whole;  // the whole volume's grid and box, without densities: the camera's and the checks'
  RenderSettings settings;  // settings.brick and settings.gradient_max set
  std::unique_ptr<DeviceBackend> backend;
};

// Collective (every process of the group): reads this process's region, agrees on the inputs
// (group.inputs_checked()), maps the values by the whole file's window, uploads the brick and
// agrees again (group.checkpoint(): one of the checkpoints the caller planned). Refuses
// (InputError) what bricks cannot do: no file, the reference backend, shadows.
BrickScene prepare_bricks(const VolumeOptions& volume, const DeviceOptions& device, const RenderOptions& render,
                          RenderGroup& group);

// Collective: renders this process's layer of a frame of `scene.settings` (camera fitted to the
// whole box), agrees (one planned checkpoint), combines the layers; on process 0 the frame
// (premultiplied RGBA, projections classified), elsewhere an empty image. `layer_ms`, if given,
// gets this process's render time.
Image render_brick_frame(BrickScene& scene, RenderGroup& group, double* layer_ms = nullptr);

}  // namespace vr::app
