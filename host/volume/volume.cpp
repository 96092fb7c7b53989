// World placement and size checks for the volume model.
#include "volume/volume.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace vr {

void place_in_world(Volume& v, WorldUnits units) {
  const glm::dvec3 s = v.source.file_spacing;
  glm::dvec3 spacing = s, origin = v.source.file_origin;
  if (units == WorldUnits::normalized) {
    const glm::dvec3 extent = glm::dvec3(v.dims - 1) * s;
    const double longest = std::max({extent.x, extent.y, extent.z});
    // A single voxel has no extent; leave its spacing as it is.
    const double scale = longest > 0 ? 1.0 / longest : 1.0;
    spacing = s * scale;
    origin = glm::dvec3(0.0);
  }
  for (int a = 0; a < 3; ++a) {
    // An axis with one voxel has no extent, so its spacing never matters: keep it finite.
    if (v.dims[a] == 1 && !(std::fabs(spacing[a]) <= double(std::numeric_limits<float>::max()))) spacing[a] = 1.0;
    const bool fits = spacing[a] > 0 && spacing[a] <= double(std::numeric_limits<float>::max()) &&
                      float(spacing[a]) > 0.0f && std::fabs(origin[a]) <= double(std::numeric_limits<float>::max());
    if (!fits)
      throw InputError(v.source.name + ": spacing or origin does not fit float32 world coordinates" +
                       (units == WorldUnits::physical ? " (try --world normalized)" : ""));
  }
  v.spacing = glm::vec3(spacing);
  v.origin = glm::vec3(origin);
  // The box's far corner must be finite too.
  const glm::vec3 far = v.box_max();
  if (!std::isfinite(far.x) || !std::isfinite(far.y) || !std::isfinite(far.z))
    throw InputError(v.source.name + ": the volume's extent does not fit float32 world coordinates");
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

std::string Volume::channel_names() const {
  std::string names;
  for (const Channel& c : channels) names += (names.empty() ? "" : ", ") + c.name;
  return names.empty() ? "none" : names;
}

glm::vec2 value_range(const std::vector<float>& values) {
  if (values.empty()) return glm::vec2(0.0f);
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return glm::vec2(*lo, *hi);
}

}  // namespace vr
