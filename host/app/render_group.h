// How `render` shares its frames among cooperating processes. volrender runs alone (LocalGroup:
// every frame, nothing to agree on); volrender-mpi (host/mpi/) passes a group of MPI ranks, so
// this layer never includes mpi.h. Every process runs the same command line; each renders the
// frames mine() gives it and writes them itself.
#pragma once
#include <string>
#include <vector>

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
  // What this process wrote, so a group can remove it when another process fails later.
  std::vector<std::string> written;
};

}  // namespace vr::app
