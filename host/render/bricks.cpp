// The brick plan and layout (render/bricks.h).
#include "render/bricks.h"

#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>

#include "render/params.h"

namespace vr {

BrickPlan plan_bricks(const Volume& v) {
  BrickPlan plan;
  plan.grid = macrocell_dims(v.dims);  // the same cells: one brick per macrocell
  const glm::ivec3 g = plan.grid, n = v.dims;
  const size_t count = size_t(g.x) * size_t(g.y) * size_t(g.z);
  plan.index.resize(count);
  plan.min_max.resize(count);
  std::map<std::uint32_t, std::uint32_t> constant_ids;  // value bits -> table entry
  const float* d = v.density.data();
  for (int bz = 0; bz < g.z; ++bz)
    for (int by = 0; by < g.y; ++by)
      for (int bx = 0; bx < g.x; ++bx) {
        const glm::ivec3 b(bx, by, bz);
        const glm::ivec3 lo = glm::max(b * kBrickSize - 1, glm::ivec3(0));
        const glm::ivec3 hi = glm::min(b * kBrickSize + kBrickSize + 1, n - 1);
        const float first = d[size_t(lo.x) + size_t(n.x) * (size_t(lo.y) + size_t(n.y) * size_t(lo.z))];
        std::uint32_t first_bits;
        std::memcpy(&first_bits, &first, sizeof first);
        // fmin/fmax as build_macrocells takes them (NaN is ignored the same way).
        float mn = INFINITY, mx = -INFINITY;
        bool constant = std::isfinite(first);
        for (int z = lo.z; z <= hi.z; ++z)
          for (int y = lo.y; y <= hi.y; ++y) {
            const float* row = d + size_t(n.x) * (size_t(y) + size_t(n.y) * size_t(z));
            for (int x = lo.x; x <= hi.x; ++x) {
              const float value = row[x];
              mn = std::fmin(mn, value);
              mx = std::fmax(mx, value);
              std::uint32_t bits;
              std::memcpy(&bits, &value, sizeof bits);
              constant = constant && bits == first_bits;
            }
          }
        const size_t at = size_t(bx) + size_t(g.x) * (size_t(by) + size_t(g.y) * size_t(bz));
        plan.min_max[at] = {mn, mx};
        if (constant) {
          auto [it, added] = constant_ids.try_emplace(first_bits, std::uint32_t(plan.constants.size()));
          if (added) plan.constants.push_back(first);
          plan.index[at] = kBrickConstant | it->second;
        } else {
          if (plan.occupied >= kBrickConstant) throw std::length_error("brick index: too many bricks");
          plan.index[at] = std::uint32_t(plan.occupied++);
        }
      }
  return plan;
}

BrickLayout brick_layout(const BrickPlan& plan, GradientStorage gradients, size_t max_buffer_bytes) {
  if (gradients == GradientStorage::automatic) throw std::logic_error("brick_layout: resolve the gradient storage first");
  const bool stored = gradients == GradientStorage::stored;
  BrickLayout l;
  l.slot_edge = stored ? kBrickSize + 1 : kBrickSize + 3;
  l.words = stored ? 4 : 1;
  l.constants_offset = plan.index.size();
  // The atlas starts on a 16-byte boundary (float4 voxels of stored gradients).
  l.atlas_offset = (l.constants_offset + plan.constants.size() * size_t(l.words) + 3) / 4 * 4;
  const size_t slot = l.slot_floats();
  l.total_floats = l.atlas_offset + plan.occupied * slot;
  if (l.bytes() <= max_buffer_bytes || plan.occupied == 0) return l;
  // Pages of the most slots (a power of two: the kernels split a slot number with a shift) that
  // fit one buffer; `pages` may exceed what the kernels take (DeviceVolume refuses that).
  const size_t slot_bytes = slot * sizeof(float);
  if (slot_bytes > max_buffer_bytes) throw std::length_error("brick layout: one slot exceeds the largest buffer");
  while (l.page_shift < 30 && (slot_bytes << (l.page_shift + 1)) <= max_buffer_bytes) ++l.page_shift;
  const size_t per_page = size_t(1) << l.page_shift;
  l.pages = (plan.occupied + per_page - 1) / per_page;
  return l;
}

size_t dense_device_bytes(size_t voxels, GradientStorage gradients, DensityFetch fetch) {
  return voxels * sizeof(float) * (1 + (gradients == GradientStorage::stored ? 4 : 0) +
                                   (fetch == DensityFetch::image ? 1 : 0));
}

Storage resolve_storage(Storage requested, size_t dense_bytes, size_t brick_bytes, DensityFetch requested_fetch) {
  if (requested != Storage::automatic) return requested;
  if (requested_fetch == DensityFetch::image) return Storage::dense;
  return double(brick_bytes) <= kBrickAutoMaxFraction * double(dense_bytes) ? Storage::bricks : Storage::dense;
}

}  // namespace vr
