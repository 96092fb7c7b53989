// Sort-last compositing over MPI: every rank holds a layer (a premultiplied RGBA image of the
// same size, e.g. the render of its brick), and the layers are combined with "over" in a given
// visibility order. Binary swap (Ma et al. 1994) with a remainder step for any rank count:
//   1. fold: with P = 2^k + r, the first 2r ranks in visibility order pair up (0,1), (2,3), ...;
//      the back one of each pair sends its whole layer to the front one, which keeps front over
//      back. 2^k ranks remain, still in visibility order.
//   2. k swap rounds: in round i the remaining ranks whose order positions differ in bit i hold
//      the same pixel span; each keeps one half of it, sends the other half to its partner and
//      composites the half it received (the lower position is in front). After k rounds each
//      holds 1/2^k of the image, fully composited.
//   3. gather: the spans go to rank 0.
// Each rank sends at most one layer's bytes whatever P: a folded rank its whole layer once; a
// survivor gives away part of its span each round and sends the rest in the gather.
#pragma once
#include <vector>

#include <mpi.h>

#include "image/image.h"

namespace vr::mpi {

struct CompositeStats {
  double seconds = 0.0;              // this rank's time in the collective, gather included
  unsigned long long bytes_sent = 0;  // by this rank, gather included
};

// front over back, premultiplied: front + (1 - front.w) * back.
inline glm::vec4 over(const glm::vec4& front, const glm::vec4& back) { return front + (1.0f - front.w) * back; }

// Collective over `comm`. `order` lists every rank of comm once, front (nearest the eye) first,
// the same on every rank; every layer has the same size. Returns the composite on rank 0 and an
// empty image elsewhere. Throws std::invalid_argument on a bad order or mismatched sizes on
// this rank (sizes are not checked across ranks: the caller renders them from one setting).
Image composite_binary_swap(MPI_Comm comm, const Image& layer, const std::vector<int>& order,
                            CompositeStats* stats = nullptr);

// The plain reference: every rank sends its whole layer to rank 0, which composites them in
// order. P layers into one rank; used to test the binary swap.
Image composite_direct_send(MPI_Comm comm, const Image& layer, const std::vector<int>& order);

}  // namespace vr::mpi
