// Macrocell distances for empty-space leaping: the two-pass chamfer transform against the
// definition (brute force over every occupied cell).
#include <algorithm>
#include <cstdlib>
#include <random>

#include <catch2/catch.hpp>

#include "render/macrocells.h"

using namespace vr;

namespace {

std::vector<std::uint8_t> brute_force(const std::vector<std::uint8_t>& occ, glm::ivec3 n) {
  std::vector<std::uint8_t> out(occ.size());
  auto index = [&](int x, int y, int z) { return size_t(x) + size_t(n.x) * (size_t(y) + size_t(n.y) * size_t(z)); };
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        int best = 255;
        for (int k = 0; k < n.z; ++k)
          for (int j = 0; j < n.y; ++j)
            for (int i = 0; i < n.x; ++i)
              if (occ[index(i, j, k)])
                best = std::min(best, std::max({std::abs(i - x), std::abs(j - y), std::abs(k - z)}));
        out[index(x, y, z)] = std::uint8_t(best);
      }
  return out;
}

}  // namespace

TEST_CASE("macrocell distances are the chessboard distance to the nearest occupied cell", "[macrocells]") {
  std::mt19937 rng(7);
  for (const glm::ivec3 n : {glm::ivec3(1, 1, 1), glm::ivec3(7, 1, 1), glm::ivec3(9, 5, 3), glm::ivec3(12, 12, 12),
                             glm::ivec3(4, 17, 6)}) {
    for (double fill : {0.0, 0.003, 0.02, 0.2, 1.0}) {
      std::bernoulli_distribution occupied(fill);
      std::vector<std::uint8_t> occ(size_t(n.x) * size_t(n.y) * size_t(n.z));
      for (auto& o : occ) o = occupied(rng) ? 1 : 0;
      INFO("grid " << n.x << "x" << n.y << "x" << n.z << ", fill " << fill);
      CHECK(macrocell_distances(occ, n) == brute_force(occ, n));
    }
  }
}

TEST_CASE("macrocell distances cap at 255 and reject a mismatched grid", "[macrocells]") {
  const glm::ivec3 n(300, 1, 1);
  std::vector<std::uint8_t> occ(300, 0);
  occ[0] = 1;
  const auto d = macrocell_distances(occ, n);
  CHECK(d[0] == 0);
  CHECK(d[100] == 100);
  CHECK(d[254] == 254);
  CHECK(d[299] == 255);
  CHECK_THROWS_AS(macrocell_distances(occ, glm::ivec3(10, 10, 10)), std::invalid_argument);
}

// The kernel's contract (host/render/macrocells.h): every cell within the code's radius r is of
// the cell's own kind, and r is the largest such radius up to the caps (126 empty, 127 occupied;
// a cube reaching past the grid only counts cells inside it).
TEST_CASE("macrocell leap codes give the largest cube of cells like the centre one", "[macrocells]") {
  std::mt19937 rng(11);
  for (const glm::ivec3 n : {glm::ivec3(1, 1, 1), glm::ivec3(9, 5, 3), glm::ivec3(12, 12, 12), glm::ivec3(4, 17, 6)}) {
    for (double fill : {0.0, 0.05, 0.5, 0.95, 1.0}) {
      std::bernoulli_distribution occupied(fill);
      std::vector<std::uint8_t> occ(size_t(n.x) * size_t(n.y) * size_t(n.z));
      for (auto& o : occ) o = occupied(rng) ? 1 : 0;
      INFO("grid " << n.x << "x" << n.y << "x" << n.z << ", fill " << fill);
      const auto codes = macrocell_leap_codes(occ, n);
      auto index = [&](int x, int y, int z) { return size_t(x) + size_t(n.x) * (size_t(y) + size_t(n.y) * size_t(z)); };
      // Radius of the largest all-alike cube around (x, y, z), by brute force; unbounded (1000)
      // when the whole grid is alike.
      auto alike_radius = [&](int x, int y, int z) {
        const std::uint8_t kind = occ[index(x, y, z)];
        for (int r = 1;; ++r) {
          if (r > std::max({n.x, n.y, n.z})) return 1000;
          for (int k = std::max(z - r, 0); k <= std::min(z + r, n.z - 1); ++k)
            for (int j = std::max(y - r, 0); j <= std::min(y + r, n.y - 1); ++j)
              for (int i = std::max(x - r, 0); i <= std::min(x + r, n.x - 1); ++i)
                if (occ[index(i, j, k)] != kind) return r - 1;
        }
      };
      int mismatches = 0;
      for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
          for (int x = 0; x < n.x; ++x) {
            const int code = codes[index(x, y, z)], r = alike_radius(x, y, z);
            const bool occupied_cell = occ[index(x, y, z)] != 0;
            const int expected = occupied_cell ? kOccupiedLeapCode + std::min(r, 127) : 1 + std::min(r, 126);
            if (code != expected) ++mismatches;
          }
      CHECK(mismatches == 0);
    }
  }
}
