#include "mpi/agree.h"

#include <cstdio>

#include "util/error.h"

namespace vr::mpi {

app::Outcome agree(MPI_Comm comm, const app::Outcome& mine) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  // MINLOC over (ok, rank): 0 and the lowest failing rank if any failed.
  int in[2] = {mine.exit_code == 0 ? 1 : 0, rank}, out[2] = {1, 0};
  MPI_Allreduce(in, out, 1, MPI_2INT, MPI_MINLOC, comm);
  if (out[0] == 1) return {};
  const int root = out[1];
  int head[2] = {mine.exit_code, int(mine.message.size())};
  MPI_Bcast(head, 2, MPI_INT, root, comm);
  std::string message = rank == root ? mine.message : std::string(size_t(head[1]), '\0');
  MPI_Bcast(message.data(), head[1], MPI_CHAR, root, comm);
  return {head[0], message};
}

RenderGroup::RenderGroup(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm, &rank_);
  MPI_Comm_size(comm, &size_);
}

void RenderGroup::inputs_checked() {
  checked_ = true;
  const app::Outcome agreed = agree(comm_, {});
  if (agreed.exit_code != 0) {
    failure_ = agreed;
    throw Error(agreed.exit_code, "another rank failed");  // replaced by failure_ in finish()
  }
}

void RenderGroup::check_mode() const {
  if (mode == "bricks")
    throw InputError("--distribute bricks is not implemented yet (it needs a ray interval and a sub-box in the "
                     "kernels and the reference; see README \"MPI\"): use --distribute frames");
}

app::Outcome RenderGroup::finish(app::Outcome mine) {
  if (failure_) mine = *failure_;
  if (!checked_) mine = agree(comm_, mine);  // the others' inputs_checked() (or their finish())
  const app::Outcome end = agree(comm_, mine);
  if (end.exit_code != 0)
    for (const auto& path : written) std::remove(path.c_str());
  written.clear();
  return end;
}

}  // namespace vr::mpi
