// Empty-space skipping support: per-macrocell distances that let a ray leap over runs of empty
// macrocells (the kernel side is in kernels/raymarch.cl).
#pragma once
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

namespace vr {

// Chessboard (L-infinity) distance, in cells, from every cell of a dims grid (x fastest) to the
// nearest occupied cell: 0 for an occupied cell, k when every cell within k-1 cells of it (the
// cube of side 2k-1 around it) is empty. Capped at 255; 255 everywhere when nothing is occupied.
std::vector<std::uint8_t> macrocell_distances(const std::vector<std::uint8_t>& occupied, glm::ivec3 dims);

// What the ray-march kernel reads per macrocell (kernels/raymarch.cl, macrocell_leap): the radius
// r of a cube of cells around the cell that are all like it, so a ray crosses the whole cube in
// one step. Empty cell: code 1 + r, r = (distance to the nearest occupied cell) - 1, at most
// 126; occupied cell: code 128 + r, r = (distance to the nearest empty cell in the grid) - 1, at
// most 127. Capping only shortens steps, so it is always safe.
constexpr std::uint8_t kOccupiedLeapCode = 128;
std::vector<std::uint8_t> macrocell_leap_codes(const std::vector<std::uint8_t>& occupied, glm::ivec3 dims);

}  // namespace vr
