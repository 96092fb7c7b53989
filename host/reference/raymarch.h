// Scalar C++ reference of the report's renderer (sections 2.2-2.6), one ray at a time on one
// thread. Written independently of kernels/raymarch.cl and kernels/common.cl (same function
// names, same conventions, different code), so comparing the two catches real bugs.
#pragma once
#include <vector>

#include <glm/glm.hpp>

#include "image/image.h"
#include "render/settings.h"
#include "volume/volume.h"

namespace vr::reference {

// The preprocessed volume the renderer samples.
struct SampledVolume {
  const Volume& volume;
  const std::vector<glm::vec4>& gradient_density;  // from central_difference_gradient()
  float max_gradient_norm;
};

// Slab intersection of the ray o + t d with the volume's box; false on a miss.
bool ray_box_intersect(glm::vec3 o, glm::vec3 d, glm::vec3 box_min, glm::vec3 box_max, float& t_near, float& t_far);

// Standard trilinear interpolation of density and gradient at world position p.
float sample_trilinear(const SampledVolume& v, glm::vec3 p);
glm::vec4 sample_trilinear_gradient(const SampledVolume& v, glm::vec3 p);  // xyz gradient, w density
// The closest of the cell's 8 corners.
glm::vec4 sample_nearest(const SampledVolume& v, glm::vec3 p);

glm::vec3 jet_colormap(float x);

// Beer-Lambert transmittance from p to the light (report 2.6).
float shadow_transmittance(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 light);

// The report's classifier: rgb colour and opacity of one sample.
glm::vec4 classify_report(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 view_dir,
                          glm::vec3 light, float density, glm::vec3 gradient);

// Accumulated (C, A) of one ray.
glm::vec4 march_ray(const SampledVolume& v, const RenderSettings& s, glm::vec3 origin, glm::vec3 dir, glm::vec3 light);

// The whole image: pixels hold premultiplied colour and opacity, like the device's output.
Image render(const SampledVolume& v, const RenderSettings& s, const Camera& camera);

}  // namespace vr::reference
