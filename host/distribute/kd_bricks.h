// Sort-last bricks (volrender-mpi --distribute bricks, docs/mpi.md): the k-d split of a voxel
// grid into P bricks for any P, the region each brick reads (its ghost layers included), the part
// of world space it owns, and the visibility order of the bricks for a camera.
//
// The split: a box of voxel positions [lo, hi] (a brick's world box is origin + lo*spacing ..
// origin + hi*spacing) held by P ranks is cut across its longest world axis at the voxel position
// lo + round((hi - lo) * floor(P/2) / P); the low side goes to the first floor(P/2) ranks, the
// high side to the other ceil(P/2); each side is split again until one rank holds each brick.
// Neighbouring bricks share the plane; the low brick owns up to it (exclusive), the high brick
// from it (inclusive), so the bricks partition world space (scene/settings.h RenderSettings::Brick).
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "kernels/shared_types.h"
#include "scene/camera.h"
#include "scene/settings.h"
#include "volume/grid.h"

namespace vr {

// Ghost layers around a brick, in voxels: trilinear samples and central-difference gradients
// (stored or on the fly) at a brick's faces, and an isosurface refinement across a face when
// dt <= spacing, read only voxels within 2 of the owned box, so they equal the whole volume's.
constexpr int kBrickGhost = 2;

struct KdSplit {
  int axis = 0, plane = 0;  // the cut: voxel position `plane` on `axis`
  int first = 0, mid = 0, end = 0;  // ranks [first, mid) low side, [mid, end) high side
};

struct KdBricks {
  glm::ivec3 dims{0};
  std::vector<VoxelBox> owned;  // per rank: voxel positions lo..hi of its box (see above)
  std::vector<KdSplit> splits;  // every cut, parents before children
};

// Throws InputError when a box cannot be cut (fewer than 2 voxel steps on every axis that
// could take a cut) or P < 1.
KdBricks kd_split(glm::ivec3 dims, glm::dvec3 spacing, int ranks);

// The voxels rank `rank` reads: its owned box grown by kBrickGhost, clamped to the grid.
VoxelBox brick_read_region(const KdBricks& bricks, int rank);

// What rank `rank` owns in world space, for a whole grid at `origin` with `spacing` (the world
// placement of every rank's volume: the same floats everywhere); lo is its read region's.
RenderSettings::Brick brick_view(const KdBricks& bricks, int rank, glm::vec3 origin, glm::vec3 spacing);

// The ranks front (nearest the eye) to back: at each cut the side the camera looks from comes
// first (perspective: the side holding the eye; orthographic: the side the view direction
// leaves). The same for every pixel, since each side of a cut is convex.
std::vector<int> visibility_order(const KdBricks& bricks, glm::vec3 origin, glm::vec3 spacing, const Camera& camera);

}  // namespace vr
