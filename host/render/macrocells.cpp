#include "render/macrocells.h"

#include <algorithm>
#include <stdexcept>

namespace vr {

std::vector<std::uint8_t> macrocell_distances(const std::vector<std::uint8_t>& occupied, glm::ivec3 dims) {
  const size_t n = size_t(dims.x) * size_t(dims.y) * size_t(dims.z);
  if (occupied.size() != n) throw std::invalid_argument("macrocell_distances: grid size mismatch");
  constexpr int kCap = 255;
  std::vector<int> d(n);
  for (size_t i = 0; i < n; ++i) d[i] = occupied[i] ? 0 : kCap;
  // Two chamfer passes over the 26-neighbourhood with unit weights: exact for the chessboard
  // metric (every shortest chessboard path is a chain of 26-neighbour steps).
  auto at = [&](int x, int y, int z) -> int& { return d[size_t(x) + size_t(dims.x) * (size_t(y) + size_t(dims.y) * size_t(z))]; };
  auto relax = [&](int x, int y, int z, int sign) {
    int& v = at(x, y, z);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          // Neighbours already visited in this pass's order: raster order before (x, y, z).
          const int order = dz != 0 ? dz : (dy != 0 ? dy : dx);
          if (order != -sign) continue;
          const int nx = x + dx, ny = y + dy, nz = z + dz;
          if (nx < 0 || ny < 0 || nz < 0 || nx >= dims.x || ny >= dims.y || nz >= dims.z) continue;
          v = std::min(v, at(nx, ny, nz) + 1);
        }
  };
  for (int z = 0; z < dims.z; ++z)
    for (int y = 0; y < dims.y; ++y)
      for (int x = 0; x < dims.x; ++x) relax(x, y, z, +1);
  for (int z = dims.z - 1; z >= 0; --z)
    for (int y = dims.y - 1; y >= 0; --y)
      for (int x = dims.x - 1; x >= 0; --x) relax(x, y, z, -1);
  std::vector<std::uint8_t> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = std::uint8_t(std::min(d[i], kCap));
  return out;
}

std::vector<std::uint8_t> macrocell_leap_codes(const std::vector<std::uint8_t>& occupied, glm::ivec3 dims) {
  std::vector<std::uint8_t> empty(occupied.size());
  for (size_t i = 0; i < occupied.size(); ++i) empty[i] = occupied[i] ? 0 : 1;
  const std::vector<std::uint8_t> to_occupied = macrocell_distances(occupied, dims);
  const std::vector<std::uint8_t> to_empty = macrocell_distances(empty, dims);
  std::vector<std::uint8_t> codes(occupied.size());
  for (size_t i = 0; i < codes.size(); ++i)
    codes[i] = occupied[i] ? std::uint8_t(kOccupiedLeapCode + std::min(to_empty[i] - 1, 127))
                           : std::uint8_t(std::min(int(to_occupied[i]), 127));
  return codes;
}

}  // namespace vr
