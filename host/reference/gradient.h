// Scalar reference for gradient preprocessing (report section 2.1). Written independently of
// kernels/gradient.cl: the two share the data layout only.
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "volume/volume.h"

namespace vr::reference {

// Per voxel: xyz = central-difference gradient in world units, w = density (the device's packed
// layout). Boundary voxels copy the gradient of the nearest interior voxel (index clamped to
// [1, n-2] per axis); an axis with fewer than 3 voxels has zero gradient along it.
std::vector<glm::vec4> central_difference_gradient(const Volume& volume);

// max |gradient| over all voxels.
float max_gradient_norm(const std::vector<glm::vec4>& gradient_density);

}  // namespace vr::reference
