#include "mpi/compositor.h"

#include <climits>
#include <stdexcept>
#include <string>

namespace vr::mpi {
namespace {

constexpr int kTag = 1601;

// One pixel (4 floats) as an MPI datatype, so counts are in pixels.
class PixelType {
 public:
  PixelType() {
    MPI_Type_contiguous(4, MPI_FLOAT, &type_);
    MPI_Type_commit(&type_);
  }
  ~PixelType() { MPI_Type_free(&type_); }
  PixelType(const PixelType&) = delete;
  PixelType& operator=(const PixelType&) = delete;
  MPI_Datatype get() const { return type_; }

 private:
  MPI_Datatype type_ = MPI_DATATYPE_NULL;
};

struct Span {
  size_t lo = 0, hi = 0;
  size_t size() const { return hi - lo; }
};

int count_of(size_t pixels) {
  if (pixels > size_t(INT_MAX)) throw std::invalid_argument("layer too large for one MPI message");
  return int(pixels);
}

// Checks that `order` is a permutation of 0..P-1 and returns each rank's position in it.
std::vector<int> positions(const std::vector<int>& order, int P) {
  if (int(order.size()) != P) throw std::invalid_argument("visibility order must list every rank once");
  std::vector<int> pos(size_t(P), -1);
  for (int i = 0; i < P; ++i) {
    const int r = order[size_t(i)];
    if (r < 0 || r >= P || pos[size_t(r)] != -1) throw std::invalid_argument("visibility order must list every rank once");
    pos[size_t(r)] = i;
  }
  return pos;
}

// The span that swap survivor v of p2 holds after every round: bit i of v picks the half.
Span final_span(int v, int p2, size_t n) {
  Span s{0, n};
  for (int bit = 1; bit < p2; bit <<= 1) {
    const size_t mid = s.lo + s.size() / 2;
    s = (v & bit) == 0 ? Span{s.lo, mid} : Span{mid, s.hi};
  }
  return s;
}

}  // namespace

Image composite_binary_swap(MPI_Comm comm, const Image& layer, const std::vector<int>& order, CompositeStats* stats) {
  const double start = MPI_Wtime();
  int P = 1, me = 0;
  MPI_Comm_size(comm, &P);
  MPI_Comm_rank(comm, &me);
  const std::vector<int> pos = positions(order, P);
  const size_t n = layer.pixels.size();
  const int count = count_of(n);
  const PixelType pixel;
  unsigned long long sent = 0;

  int p2 = 1;
  while (p2 * 2 <= P) p2 *= 2;
  const int r = P - p2;
  // Survivor v of the fold is the rank at order position 2v (a folded pair) or v + r.
  auto survivor_rank = [&](int v) { return v < r ? order[size_t(2 * v)] : order[size_t(v + r)]; };

  std::vector<glm::vec4> buf = layer.pixels, in(n);
  const int my = pos[size_t(me)];
  int v = -1;  // this rank's position among the survivors, -1 once folded away
  if (my < 2 * r) {
    if (my % 2 == 1) {
      MPI_Send(buf.data(), count, pixel.get(), order[size_t(my - 1)], kTag, comm);
      sent += n * sizeof(glm::vec4);
    } else {
      MPI_Recv(in.data(), count, pixel.get(), order[size_t(my + 1)], kTag, comm, MPI_STATUS_IGNORE);
      for (size_t i = 0; i < n; ++i) buf[i] = over(buf[i], in[i]);
      v = my / 2;
    }
  } else {
    v = my - r;
  }

  if (v >= 0) {
    Span span{0, n};
    for (int bit = 1; bit < p2; bit <<= 1) {
      const int pv = v ^ bit, partner = survivor_rank(pv);
      const size_t mid = span.lo + span.size() / 2;
      const bool low = (v & bit) == 0;
      const Span keep = low ? Span{span.lo, mid} : Span{mid, span.hi};
      const Span give = low ? Span{mid, span.hi} : Span{span.lo, mid};
      MPI_Sendrecv(buf.data() + give.lo, count_of(give.size()), pixel.get(), partner, kTag, in.data(),
                   count_of(keep.size()), pixel.get(), partner, kTag, comm, MPI_STATUS_IGNORE);
      sent += give.size() * sizeof(glm::vec4);
      const bool in_front = v < pv;  // lower survivor positions are nearer the eye
      for (size_t i = keep.lo; i < keep.hi; ++i)
        buf[i] = in_front ? over(buf[i], in[i - keep.lo]) : over(in[i - keep.lo], buf[i]);
      span = keep;
    }
  }

  // Gather every survivor's span on rank 0.
  Image out;
  std::vector<int> counts, displs;
  if (me == 0) {
    out = Image(layer.width, layer.height);
    counts.assign(size_t(P), 0);
    displs.assign(size_t(P), 0);
    for (int s = 0; s < p2; ++s) {
      const Span sp = final_span(s, p2, n);
      counts[size_t(survivor_rank(s))] = count_of(sp.size());
      displs[size_t(survivor_rank(s))] = count_of(sp.lo);
    }
  }
  const Span mine = v >= 0 ? final_span(v, p2, n) : Span{0, 0};
  MPI_Gatherv(buf.data() + mine.lo, count_of(mine.size()), pixel.get(), me == 0 ? out.pixels.data() : nullptr,
              counts.data(), displs.data(), pixel.get(), 0, comm);
  if (me != 0) sent += mine.size() * sizeof(glm::vec4);
  if (stats) *stats = {MPI_Wtime() - start, sent};
  return out;
}

Image composite_direct_send(MPI_Comm comm, const Image& layer, const std::vector<int>& order) {
  int P = 1, me = 0;
  MPI_Comm_size(comm, &P);
  MPI_Comm_rank(comm, &me);
  positions(order, P);
  const size_t n = layer.pixels.size();
  const PixelType pixel;
  std::vector<glm::vec4> all(me == 0 ? n * size_t(P) : 0);
  MPI_Gather(layer.pixels.data(), count_of(n), pixel.get(), all.data(), count_of(n), pixel.get(), 0, comm);
  if (me != 0) return {};
  Image out(layer.width, layer.height);
  for (size_t i = 0; i < n; ++i) {
    glm::vec4 acc = all[size_t(order[0]) * n + i];
    for (int k = 1; k < P; ++k) acc = over(acc, all[size_t(order[size_t(k)]) * n + i]);
    out.pixels[i] = acc;
  }
  return out;
}

}  // namespace vr::mpi
