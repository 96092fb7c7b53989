// How `render` shares its frames among cooperating processes. volrender runs alone (LocalGroup:
// every frame, nothing to agree on); volrender-mpi (host/mpi/) passes a group of MPI ranks, so
// this layer never includes mpi.h. Every process runs the same command line; each renders the
// frames mine() gives it and writes them itself, or (bricks) its brick of every frame, which the
// group combines for process 0 to write.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "image/image.h"
#include "distribute/kd_bricks.h"
#include "scene/camera.h"
#include "scene/settings.h"

namespace vr::app {

class RenderGroup {
 public:
  virtual ~RenderGroup() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  // Frames are dealt round-robin, so a turntable's or a series' cost spreads evenly.
  bool mine(int frame) const { return frame % size() == rank(); }
  // Called by every process once its inputs are checked (command line, every file, output
  // options) and before it writes anything. A group of several agrees there: if any process
  // failed, every one throws the same Error (the lowest failing rank's) and no frame is written.
  // A later failure (device, write) is agreed on at the end, and every process then removes
  // what it wrote.
  virtual void inputs_checked() {}
  // The --distribute mode the group was asked for; throws InputError for one it cannot do.
  virtual void check_mode() const {}

  // Sort-last bricks (volrender-mpi --distribute bricks, docs/mpi.md): every process renders
  // its brick of each frame (distribute/kd_bricks.h) and the layers are combined on process 0.
  virtual bool bricks() const { return false; }
  // Further agreement points after inputs_checked(), for work that may fail on one process
  // before a collective step (the device upload, a frame's render): plan_checkpoints(n) first,
  // with n the count of checkpoint() calls a run makes after inputs_checked() when it succeeds;
  // a process that fails in between then still matches the others' next checkpoint.
  virtual void plan_checkpoints(int) {}
  virtual void checkpoint() {}
  // Collective steps of a bricked render (called by every process, after a checkpoint):
  // the min and max of a pair, the max of a value, and the frame's layers combined: composite
  // and isosurface by "over" in visibility order, projections' raw (value, samples) by max, min
  // or sum (RenderSettings::Brick). The result on process 0, an empty image elsewhere.
  virtual std::array<double, 2> reduce_range(std::array<double, 2> range) { return range; }
  virtual float reduce_max(float value) { return value; }
  virtual Image combine(const Image& layer, const KdBricks&, const RenderSettings&, const Camera&, glm::vec3 /*origin*/,
                        glm::vec3 /*spacing*/) {
    return layer;
  }
  // What this process wrote, so a group can remove it when another process fails later.
  std::vector<std::string> written;
};

}  // namespace vr::app
