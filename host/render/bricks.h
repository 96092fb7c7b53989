// Brick storage of a volume on the device (VR_STORAGE_BRICKS; the layout the kernels read is in
// kernels/common.cl): which 8^3 bricks are constant, the index, the buffer's layout and its size,
// and the `--storage auto` decision. The atlas itself is built on the device a slab at a time
// (DeviceVolume, kernels/bricks.cl), so the dense volume never has to fit there.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "kernels/shared_types.h"
#include "scene/modes.h"
#include "volume/volume.h"

namespace vr {

constexpr int kBrickSize = VR_BRICK_SIZE;
constexpr std::uint32_t kBrickConstant = 0x80000000u;  // index word of a constant brick (| its table entry)

// The bricks of a volume, from its densities alone. Brick b covers the cells whose lower corner
// lies in [b*8, b*8+7] on each axis (cells, as vol_cell clamps them, end at n-2, so the grid is
// the macrocell grid); its samples, their stored gradients' stencils and the on-the-fly stencils
// touch voxels b*8-1 .. b*8+9 (clamped to the volume), the macrocell's min/max range too. A brick
// is constant when every one of those voxels has the same finite value (bit for bit): then its
// samples are that value and every gradient there is exactly 0, in either gradient layout.
struct BrickPlan {
  glm::ivec3 grid{1};
  std::vector<std::uint32_t> index;  // per brick, x-fastest: kBrickConstant | constant, or atlas slot
  std::vector<float> constants;      // distinct constant densities
  std::vector<glm::vec2> min_max;    // per brick: min and max over voxels b*8-1 .. b*8+9 (macrocells)
  size_t occupied = 0;               // non-constant bricks: atlas slots
};
BrickPlan plan_bricks(const Volume& volume);

// Where the parts of the brick buffer start, in floats: index words, the constant table
// (`words` floats each), the atlas (slot_edge^3 voxels of `words` floats per occupied brick).
struct BrickLayout {
  int slot_edge = 0;  // 9 for stored gradients (one voxel above), 11 on the fly (one below, two above)
  int words = 0;      // floats a voxel: 4 (gx, gy, gz, density) stored, 1 (density) on the fly
  size_t constants_offset = 0, atlas_offset = 0, total_floats = 0;
  size_t bytes() const { return total_floats * sizeof(float); }
};
BrickLayout brick_layout(const BrickPlan& plan, GradientStorage gradients);

// Device bytes of the dense layout: the density buffer, the packed gradients when stored, and
// a density image when fetched from one.
size_t dense_device_bytes(size_t voxels, GradientStorage gradients, DensityFetch fetch);

// `automatic` resolved: bricks when they take at most 2/3 of the dense bytes (they save at least
// a third of the device memory the volume needs). A density image rules bricks out.
constexpr double kBrickAutoMaxFraction = 2.0 / 3.0;
Storage resolve_storage(Storage requested, size_t dense_bytes, size_t brick_bytes, DensityFetch fetch);

}  // namespace vr
