// Brick storage of a volume on the device (VR_STORAGE_BRICKS; the layout the kernels read is in
// kernels/common.cl): which 8^3 bricks are constant, the index, the buffer's layout and its size,
// and the `--storage auto` decision. The atlas itself is built on the device a slab at a time
// (DeviceVolume, kernels/bricks.cl), so the dense volume never has to fit there.
#pragma once
#include <cstddef>
#include <algorithm>
#include <cstdint>
#include <limits>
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
// When that buffer would exceed `max_buffer_bytes` (the device's largest allocation), the atlas
// goes into pages of 2^page_shift slots each, buffers of their own (VR_BRICK_PAGED, kernels/
// common.cl), and the first buffer keeps the index and the constants (atlas_offset floats).
struct BrickLayout {
  int slot_edge = 0;  // 9 for stored gradients (one voxel above), 11 on the fly (one below, two above)
  int words = 0;      // floats a voxel: 4 (gx, gy, gz, density) stored, 1 (density) on the fly
  size_t constants_offset = 0, atlas_offset = 0, total_floats = 0;
  size_t pages = 0;    // atlas pages; 0: everything in one buffer
  int page_shift = 0;  // log2 of the slots a page holds (pages > 0)
  size_t slot_floats() const { return size_t(slot_edge) * size_t(slot_edge) * size_t(slot_edge) * size_t(words); }
  size_t bytes() const { return total_floats * sizeof(float); }
  // The first buffer's floats: all of them, or with pages the index and the constants.
  size_t first_buffer_floats() const { return pages > 0 ? atlas_offset : total_floats; }
  // Slots of page p (the last one may hold fewer).
  size_t page_slots(size_t p, size_t occupied) const {
    const size_t full = size_t(1) << page_shift, first = p * full;
    return first >= occupied ? 0 : std::min(full, occupied - first);
  }
};
BrickLayout brick_layout(const BrickPlan& plan, GradientStorage gradients,
                         size_t max_buffer_bytes = std::numeric_limits<size_t>::max());

// Device bytes of the dense layout: the density buffer, the packed gradients when stored, and
// a density image when fetched from one.
size_t dense_device_bytes(size_t voxels, GradientStorage gradients, DensityFetch fetch);

// `automatic` resolved: bricks when they take at most 2/3 of the dense bytes (they save at least
// a third of the device memory the volume needs). A density image asked for (`requested_fetch`)
// rules bricks out; with `automatic` fetch the dense bytes are those of the fetch the device
// would get (its image on a GPU), and bricks, if chosen, read the buffer.
constexpr double kBrickAutoMaxFraction = 2.0 / 3.0;
Storage resolve_storage(Storage requested, size_t dense_bytes, size_t brick_bytes, DensityFetch requested_fetch);

}  // namespace vr
