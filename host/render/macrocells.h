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

}  // namespace vr
