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
// f on rank f mod P). main() finishes the protocol: finish() matches the agreement of
// inputs_checked() on a rank that failed before it, then agrees on the end result and removes
// this rank's frames if any rank failed. Every rank thus makes the same two collective calls.
class RenderGroup : public app::RenderGroup {
 public:
  explicit RenderGroup(MPI_Comm comm);
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void inputs_checked() override;
  void check_mode() const override;
  app::Outcome finish(app::Outcome mine);
  std::string mode = "frames";  // --distribute

 private:
  MPI_Comm comm_;
  int rank_ = 0, size_ = 1;
  bool checked_ = false;
  std::optional<app::Outcome> failure_;  // what inputs_checked() agreed on, if a failure
};

}  // namespace vr::mpi
