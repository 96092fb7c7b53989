#include "mpi/agree.h"

#include <climits>
#include <cstdio>
#include <vector>

#include "mpi/compositor.h"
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

void RenderGroup::checkpoint() {
  const app::Outcome agreed = agree(comm_, {});
  ++passed_;
  if (agreed.exit_code != 0) {
    failure_ = agreed;
    throw Error(agreed.exit_code, "another rank failed");  // replaced by failure_ in finish()
  }
}

std::array<double, 2> RenderGroup::reduce_range(std::array<double, 2> range) {
  double in[2] = {-range[0], range[1]}, out[2] = {0, 0};
  MPI_Allreduce(in, out, 2, MPI_DOUBLE, MPI_MAX, comm_);
  return {-out[0], out[1]};
}

float RenderGroup::reduce_max(float value) {
  float out = 0;
  MPI_Allreduce(&value, &out, 1, MPI_FLOAT, MPI_MAX, comm_);
  return out;
}

Image RenderGroup::combine(const Image& layer, const KdBricks& bricks, const RenderSettings& s, const Camera& camera,
                           glm::vec3 origin, glm::vec3 spacing) {
  const double start = MPI_Wtime();
  if (s.blend == Blend::composite || s.blend == Blend::isosurface) {
    // Premultiplied layers, "over" front to back; an isosurface hit is opaque, so the front-most
    // brick's hit (the whole ray's first) covers those behind it.
    CompositeStats stats;
    Image out = composite_binary_swap(comm_, layer, visibility_order(bricks, origin, spacing, camera), &stats);
    last_combine_seconds = stats.seconds;
    last_combine_bytes = stats.bytes_sent;
    return out;
  }
  // Projections: (value, samples) per pixel; the value by max, min or sum, the samples summed.
  const size_t n = layer.pixels.size();
  if (n > size_t(INT_MAX)) throw InputError("image too large for one MPI message");
  std::vector<float> value(n), samples(n), value_out(rank_ == 0 ? n : 0), samples_out(rank_ == 0 ? n : 0);
  for (size_t i = 0; i < n; ++i) {
    value[i] = layer.pixels[i].x;
    samples[i] = layer.pixels[i].y;
  }
  const MPI_Op op = s.blend == Blend::mip ? MPI_MAX : s.blend == Blend::minip ? MPI_MIN : MPI_SUM;
  MPI_Reduce(value.data(), value_out.data(), int(n), MPI_FLOAT, op, 0, comm_);
  MPI_Reduce(samples.data(), samples_out.data(), int(n), MPI_FLOAT, MPI_SUM, 0, comm_);
  last_combine_seconds = MPI_Wtime() - start;
  last_combine_bytes = rank_ == 0 ? 0 : 2 * n * sizeof(float);
  if (rank_ != 0) return {};
  Image out(layer.width, layer.height);
  for (size_t i = 0; i < n; ++i) out.pixels[i] = glm::vec4(value_out[i], samples_out[i], 0.0f, 0.0f);
  return out;
}

app::Outcome RenderGroup::finish(app::Outcome mine) {
  if (failure_) mine = *failure_;
  // A rank that failed on its own matches the agreement the others reach next: their
  // inputs_checked(), or their next planned checkpoint() (or their finish()).
  if (!checked_ || (!failure_ && mine.exit_code != 0 && passed_ < planned_)) mine = agree(comm_, mine);
  const app::Outcome end = agree(comm_, mine);
  if (end.exit_code != 0)
    for (const auto& path : written) std::remove(path.c_str());
  written.clear();
  return end;
}

}  // namespace vr::mpi
