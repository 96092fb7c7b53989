// Central differences on the host, one voxel at a time, in float like the kernel (the maximum
// norm is accumulated in double).
#include "reference/gradient.h"

#include <algorithm>
#include <cmath>

namespace vr::reference {

std::vector<glm::vec4> central_difference_gradient(const Volume& v) {
  const glm::ivec3 n = v.dims;
  std::vector<glm::vec4> out(v.voxel_count());
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        // The voxel whose stencil we evaluate: clamped into the interior on each axis.
        const int ci = n.x >= 3 ? std::clamp(i, 1, n.x - 2) : i;
        const int cj = n.y >= 3 ? std::clamp(j, 1, n.y - 2) : j;
        const int ck = n.z >= 3 ? std::clamp(k, 1, n.z - 2) : k;
        glm::vec3 g(0.0f);
        // Divide by the world distance between the two neighbours: 2 * spacing.
        if (n.x >= 3) g.x = (v.at(ci + 1, cj, ck) - v.at(ci - 1, cj, ck)) / (2.0f * v.spacing.x);
        if (n.y >= 3) g.y = (v.at(ci, cj + 1, ck) - v.at(ci, cj - 1, ck)) / (2.0f * v.spacing.y);
        if (n.z >= 3) g.z = (v.at(ci, cj, ck + 1) - v.at(ci, cj, ck - 1)) / (2.0f * v.spacing.z);
        out[v.index(i, j, k)] = glm::vec4(g, v.at(i, j, k));
      }
  return out;
}

float max_gradient_norm(const std::vector<glm::vec4>& gd) {
  double m = 0;
  for (const auto& g : gd) m = std::max(m, std::sqrt(double(g.x) * g.x + double(g.y) * g.y + double(g.z) * g.z));
  return float(m);
}

}  // namespace vr::reference
