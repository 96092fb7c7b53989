// Ranks agreeing on one outcome, so a failure anywhere ends every rank with the same exit code
// and rank 0 prints the one line (instead of MPI_Abort's banner from each).
#pragma once
#include <optional>
#include <string>

#include <mpi.h>

#include "app/render_group.h"
#include "app/run.h"

namespace vr::mpi {

// Collective: if every rank passes exit code 0, returns success; otherwise the exit code and
// message of the lowest rank that failed, on every rank.
app::Outcome agree(MPI_Comm comm, const app::Outcome& mine);

// The ranks of `comm` rendering one `render` command line together (--distribute frames: frame
// f on rank f mod P; bricks: every rank one brick of every frame, combined on rank 0). main()
// finishes the protocol: finish() matches the agreement of inputs_checked() (or of the next
// planned checkpoint()) on a rank that failed before it, then agrees on the end result and
// removes this rank's frames if any rank failed. Every rank thus makes the same agreements, and
// no rank enters a collective step (a reduction, the compositing) that a failed rank skips.
class RenderGroup : public app::RenderGroup {
 public:
  explicit RenderGroup(MPI_Comm comm);
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void inputs_checked() override;
  bool bricks() const override { return mode == "bricks"; }
  void plan_checkpoints(int n) override { planned_ = n; }
  void checkpoint() override;
  std::array<double, 2> reduce_range(std::array<double, 2> range) override;
  float reduce_max(float value) override;
  Image combine(const Image& layer, const KdBricks& bricks, const RenderSettings& settings, const Camera& camera,
                glm::vec3 origin, glm::vec3 spacing) override;
  app::Outcome finish(app::Outcome mine);
  std::string mode = "frames";  // --distribute
  // Compositing statistics of the last combine() (bench).
  double last_combine_seconds = 0;
  unsigned long long last_combine_bytes = 0;

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  bool checked_ = false;
  int planned_ = 0, passed_ = 0;  // checkpoints after inputs_checked()
  std::optional<app::Outcome> failure_;  // what inputs_checked() agreed on, if a failure
};

}  // namespace vr::mpi
