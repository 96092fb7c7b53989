// The k-d split of sort-last bricks (distribute/kd_bricks.h).
#include "distribute/kd_bricks.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "util/error.h"

namespace vr {
namespace {

void split(KdBricks& out, VoxelBox box, glm::dvec3 spacing, int first, int count) {
  if (count == 1) {
    out.owned[size_t(first)] = box;
    return;
  }
  // The longest world axis that can take a cut (at least 2 voxel steps, so both sides keep one).
  int axis = -1;
  double longest = -1;
  for (int a = 0; a < 3; ++a) {
    const int steps = box.hi[a] - box.lo[a];
    const double extent = double(steps) * spacing[a];
    if (steps >= 2 && extent > longest) {
      longest = extent;
      axis = a;
    }
  }
  if (axis < 0)
    throw InputError("--distribute bricks: the volume (" + std::to_string(out.dims.x) + "x" + std::to_string(out.dims.y) +
                     "x" + std::to_string(out.dims.z) + ") is too small for " + std::to_string(out.owned.size()) +
                     " bricks");
  const int low = count / 2, lo = box.lo[axis], hi = box.hi[axis];
  int plane = lo + int(std::lround(double(hi - lo) * double(low) / double(count)));
  plane = std::min(std::max(plane, lo + 1), hi - 1);
  out.splits.push_back({axis, plane, first, first + low, first + count});
  VoxelBox a = box, b = box;
  a.hi[axis] = plane;
  b.lo[axis] = plane;
  split(out, a, spacing, first, low);
  split(out, b, spacing, first + low, count - low);
}

}  // namespace

KdBricks kd_split(glm::ivec3 dims, glm::dvec3 spacing, int ranks) {
  if (ranks < 1) throw InputError("--distribute bricks: needs at least one rank");
  KdBricks out;
  out.dims = dims;
  out.owned.resize(size_t(ranks));
  split(out, VoxelBox{glm::ivec3(0), dims - 1}, spacing, 0, ranks);
  return out;
}

VoxelBox brick_read_region(const KdBricks& bricks, int rank) {
  const VoxelBox& o = bricks.owned.at(size_t(rank));
  return {glm::max(o.lo - kBrickGhost, glm::ivec3(0)), glm::min(o.hi + kBrickGhost, bricks.dims - 1)};
}

RenderSettings::Brick brick_view(const KdBricks& bricks, int rank, glm::vec3 origin, glm::vec3 spacing) {
  const VoxelBox& o = bricks.owned.at(size_t(rank));
  RenderSettings::Brick b;
  b.lo = brick_read_region(bricks, rank).lo;
  // Positions as Volume::position computes them, so neighbours' planes are the same floats.
  b.whole_min = origin;
  b.whole_max = origin + glm::vec3(bricks.dims - 1) * spacing;
  const glm::vec3 lo = origin + glm::vec3(o.lo) * spacing, hi = origin + glm::vec3(o.hi) * spacing;
  for (int a = 0; a < 3; ++a) {
    b.own_min[a] = o.lo[a] == 0 ? -VR_BRICK_UNBOUNDED : lo[a];
    b.own_max[a] = o.hi[a] == bricks.dims[a] - 1 ? VR_BRICK_UNBOUNDED : hi[a];
  }
  return b;
}

std::vector<int> visibility_order(const KdBricks& bricks, glm::vec3 origin, glm::vec3 spacing, const Camera& camera) {
  const glm::vec3 forward = camera.look_at - camera.position;
  std::vector<int> order;
  // The splits of ranks [first, end) start at the first one whose range is exactly that.
  std::function<void(int, int)> visit = [&](int first, int end) {
    if (end - first == 1) {
      order.push_back(first);
      return;
    }
    for (const KdSplit& s : bricks.splits)
      if (s.first == first && s.end == end) {
        const float plane = (origin + glm::vec3(float(s.plane)) * spacing)[s.axis];
        const bool low_first = camera.projection == Projection::orthographic ? forward[s.axis] > 0.0f
                                                                             : camera.position[s.axis] < plane;
        if (low_first) {
          visit(s.first, s.mid);
          visit(s.mid, s.end);
        } else {
          visit(s.mid, s.end);
          visit(s.first, s.mid);
        }
        return;
      }
  };
  visit(0, int(bricks.owned.size()));
  return order;
}

}  // namespace vr
