// World placement and size checks for the volume model.
#include "volume/volume.h"

#include <algorithm>
#include <limits>

#include "util/error.h"

namespace vr {

void place_in_world(Volume& v, WorldUnits units) {
  const glm::dvec3 s = v.source.file_spacing;
  if (units == WorldUnits::physical) {
    v.spacing = glm::vec3(s);
    v.origin = glm::vec3(v.source.file_origin);
    return;
  }
  const glm::dvec3 extent = glm::dvec3(v.dims - 1) * s;
  const double longest = std::max({extent.x, extent.y, extent.z});
  // A single voxel has no extent; leave its spacing as it is.
  const double scale = longest > 0 ? 1.0 / longest : 1.0;
  v.spacing = glm::vec3(s * scale);
  v.origin = glm::vec3(0.0f);
}

size_t checked_voxel_count(const std::string& what, long long nx, long long ny, long long nz, const VolumeLimits& limits) {
  const long long d[3] = {nx, ny, nz};
  for (long long n : d) {
    if (n <= 0) throw InputError(what + ": dimensions " + std::to_string(nx) + "x" + std::to_string(ny) + "x" +
                                 std::to_string(nz) + " must all be positive");
    if (n > limits.max_dim)
      throw InputError(what + ": dimension " + std::to_string(n) + " exceeds the limit of " + std::to_string(limits.max_dim));
  }
  // Each factor is < 2^16 here, so the product fits in 64 bits.
  const unsigned long long count = (unsigned long long)nx * (unsigned long long)ny * (unsigned long long)nz;
  if (count > limits.max_voxels)
    throw InputError(what + ": " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) + " = " +
                     std::to_string(count) + " voxels exceeds the limit of " + std::to_string(limits.max_voxels) +
                     " (--max-voxels)");
  return size_t(count);
}

glm::vec2 value_range(const std::vector<float>& values) {
  if (values.empty()) return glm::vec2(0.0f);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return glm::vec2(*lo, *hi);
}

}  // namespace vr
