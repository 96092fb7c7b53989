// Colormap lookup and evaluation; the published tables themselves are in the generated
// colormap_tables.cpp.
#include "scene/colormaps.h"

#include <algorithm>
#include <cmath>

namespace vr {
namespace colormap_data {
extern const Colormap kPresets[kColormapNames.size()];  // colormap_tables.cpp
}  // namespace colormap_data

std::string colormap_names_joined(std::string_view separator) {
  std::string joined;
  for (const auto name : kColormapNames) {
    if (!joined.empty()) joined += separator;
    joined += name;
  }
  return joined;
}

std::optional<Colormap> find_colormap(std::string_view name) noexcept {
  for (const Colormap& map : colormap_data::kPresets)
    if (map.name == name) return map;
  return std::nullopt;
}

glm::vec3 sample_colormap(const Colormap& map, float x) noexcept {
  if (!(x >= 0.0f)) x = 0.0f;  // also NaN
  if (x > 1.0f) x = 1.0f;
  const std::size_t last = map.size - 1;
  if (!map.x) {
    // Uniform table: O(1) instead of a search; t = scaled - lo is exact, so x = i/last hits
    // entry i (t = 0) or lands t = 1 on it from the left.
    const float scaled = x * static_cast<float>(last);
    const std::size_t lo = std::min(static_cast<std::size_t>(scaled), last - 1);
    const float t = scaled - static_cast<float>(lo);
    return glm::mix(map.color(lo), map.color(lo + 1), t);
  }
  // Control points: the first one strictly right of x, then interpolate from its predecessor.
  const std::size_t hi = static_cast<std::size_t>(std::upper_bound(map.x, map.x + map.size, x) - map.x);
  if (hi == 0) return map.color(0);
  if (hi > last) return map.color(last);
  const float x0 = map.x[hi - 1], x1 = map.x[hi];
  const float t = (x - x0) / (x1 - x0);  // x1 > x0: positions are strictly increasing
  return glm::mix(map.color(hi - 1), map.color(hi), t);
}

}  // namespace vr
