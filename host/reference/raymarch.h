// Scalar C++ reference of the report's renderer (sections 2.2-2.6), one ray at a time on one
// thread. Written independently of kernels/ (raymarch.cl, its stages, ray_sample.cl, common.cl) (same function
// names, same conventions, different code), so comparing the two catches real bugs.
//
// What it shares with the device path, and why: the scene (scene/: settings, camera placement,
// TF control points, validation), the volume (volume/) and the image type (image/) are the
// inputs both sides render; kernels/shared_types.h gives it only the written specification's
// constants (the gradient threshold, the isosurface refinement steps, the macrocell edge). It
// derives everything else itself from the scene and README's conventions: camera rays, the
// light position, the clipped box, TF values from the control points (never the device's
// table), the macrocell grid and the light grid. It includes nothing from render/ or cl/ and
// builds without the OpenCL headers (CMakeLists.txt enforces it), so a bug in the device path's
// host code (render/params.cpp, render/lut.cpp) cannot hide in code both sides call.
#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include <glm/glm.hpp>

#include "image/image.h"
#include "scene/settings.h"
#include "volume/volume.h"

namespace vr::reference {

// Samples processed, counted like the kernel counts them (primary samples visited, shadow-ray
// samples taken).
struct SampleCounts {
  unsigned long long primary = 0, shadow = 0;
};

// The preprocessed volume the renderer samples.
struct SampledVolume {
  const Volume& volume;
  const std::vector<glm::vec4>& gradient_density;  // from central_difference_gradient()
  float max_gradient_norm;
  SampleCounts* counts = nullptr;  // optional
  // Filled by render() for one frame: macrocells that cannot contribute (empty-space
  // skipping) and the light transmittance grid of --shadows volume.
  const std::vector<bool>* empty_cells = nullptr;
  const Volume* light_volume = nullptr;
};

// Per macrocell: true when no sample inside can contribute to a composite render.
std::vector<bool> empty_macrocells(const Volume& volume, const RenderSettings& s);

// The light transmittance grid of --shadows volume: T at light-grid points by shadow rays (for
// media the optical depth, shadow_optical_depth).
Volume light_volume(const SampledVolume& v, const RenderSettings& s, glm::vec3 light);

// Slab intersection of the ray o + t d with the volume's box; false on a miss.
bool ray_box_intersect(glm::vec3 o, glm::vec3 d, glm::vec3 box_min, glm::vec3 box_max, float& t_near, float& t_far);

// Standard trilinear interpolation of density and gradient at world position p.
float sample_trilinear(const SampledVolume& v, glm::vec3 p);
glm::vec4 sample_trilinear_gradient(const SampledVolume& v, glm::vec3 p);  // xyz gradient, w density
// The closest of the cell's 8 corners.
glm::vec4 sample_nearest(const SampledVolume& v, glm::vec3 p);

glm::vec3 jet_colormap(float x);

// Beer-Lambert transmittance from p to the light (report 2.6), inside the clipped box.
float shadow_transmittance(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 light);

// The optical depth in density x length from p to the light (the integral shadow_transmittance
// takes the exponential of, without kappa): media's RGB extinction multiplies it per channel.
double shadow_optical_depth(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 light);

// Unit vector from p towards the light: along --light-dir, or to the point light; a sample at
// the light itself (the first sample of a headlight camera inside the volume) is lit along the
// view ray, as every sample of a headlight is.
glm::vec3 towards_light(const RenderSettings& s, glm::vec3 light, glm::vec3 p, glm::vec3 view_dir);

// The light reaching p: a shadow ray, a light-volume lookup, or 1 without shadows.
float light_transmittance(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 light);

// The TF's straight colour and opacity at a density, from its control points.
glm::vec4 tf_evaluate(const TransferFunction& tf, float density);

// The largest TF opacity over densities [lo, hi] (clamped to [0,1], swapped if lo > hi).
float max_alpha(const TransferFunction& tf, float lo, float hi);

// The light's world position for a camera: the camera (headlight), --light, or camera + offset.
glm::vec3 light_position(const RenderSettings& s, const Camera& camera);

// The jitter hash: an offset in [0,1) per pixel and frame.
float jitter_offset(uint32_t px, uint32_t py, uint32_t frame);

// The primary ray of pixel (px, py).
void primary_ray(const Camera& camera, int px, int py, glm::vec3& origin, glm::vec3& dir);

// VTK-style shading of a base colour with the negative gradient as normal.
glm::vec3 shade_surface(const RenderSettings& s, glm::vec3 p, glm::vec3 view_dir, glm::vec3 light, glm::vec3 base,
                        glm::vec3 gradient, float transmittance);

// The tf classifier: straight colour and opacity (corrected for dt) of one sample.
glm::vec4 classify_tf(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 view_dir, glm::vec3 light,
                      float density, glm::vec3 gradient);

// The report's classifier: rgb colour and opacity of one sample.
glm::vec4 classify_report(const SampledVolume& v, const RenderSettings& s, glm::vec3 p, glm::vec3 view_dir,
                          glm::vec3 light, float density, glm::vec3 gradient);

// --- What the stages of the march (march.cpp) share with the sampling code (raymarch.cpp).
// The volume's box cut by every --clip slab (docs/conventions.md "Cameras, clipping, jitter").
void clipped(const SampledVolume& v, const RenderSettings& s, glm::vec3& lo, glm::vec3& hi);
// The macrocell holding p, clamped into the grid.
size_t macrocell_index(const Volume& volume, glm::vec3 p);
// The TF's own opacity at a density (clamped to [0, 1], NaN as 0), from its control points.
float tf_alpha(const TransferFunction& tf, float density);
// Density, and gradient, at p by the scene's interpolation.
float sample_density(const SampledVolume& v, const RenderSettings& s, glm::vec3 p);
// A channel of the volume, and its colour (Volume::color), at p by the scene's interpolation.
float sample_channel(const SampledVolume& v, const RenderSettings& s, const Channel& channel, glm::vec3 p);
glm::vec3 sample_color(const SampledVolume& v, const RenderSettings& s, glm::vec3 p);
glm::vec3 sample_gradient(const SampledVolume& v, const RenderSettings& s, glm::vec3 p);
// A projected or isosurface value's straight colour and opacity (the TF's, opacity-corrected
// when compositing, or the colormap's with opacity 1).
glm::vec4 classify_value(const RenderSettings& s, float v);
// What gradient norms are divided by: --gradient-max when given, else the volume's largest.
float gradient_norm_scale(const SampledVolume& v, const RenderSettings& s);

// The samples of one ray: o + (t_start + (k + jitter) dt) d for k = 0 .. count-1, from where it
// enters the clipped box (0 from inside) to where it leaves it (docs/conventions.md).
struct RaySamples {
  glm::vec3 origin{0.0f}, dir{0.0f};
  float t_start = 0.0f, t_end = 0.0f, jitter = 0.0f, dt = 0.0f;
  int count = 0;
  glm::vec3 position(float k) const { return origin + (t_start + (k + jitter) * dt) * dir; }
  // A depth: the distance from the ray's origin (the camera, or for the orthographic camera the
  // ray's point on the image plane).
  float distance(glm::vec3 p) const { return glm::distance(origin, p); }
};
// False when the ray misses the clipped box (no samples).
bool ray_samples(const SampledVolume& v, const RenderSettings& s, glm::vec3 origin, glm::vec3 dir, float jitter,
                 RaySamples& ray);

// What a stage of the march gives a pixel: premultiplied colour and opacity, and the depth of the
// sample the blend mode picks, +inf where none.
struct MarchResult {
  glm::vec4 rgba{0.0f};
  float depth = std::numeric_limits<float>::infinity();
};
// The three stages, named as the kernel's (kernels/march_*.cl), written independently of them.
// Compositing (forward or backward, the report classifier or a TF; the depth is where the
// opacity from the front reaches s.depth_threshold).
MarchResult march_composite(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray, glm::vec3 light);
// --preintegrate: the ray's segments between consecutive points of t_start, its samples and t_end
// (the partial end segments included), each classified by classify_segment and shaded at its
// midpoint, composited like samples.
//
// The premultiplied colour and opacity of a segment of `length` whose density runs linearly from
// rho_front (its end nearer the eye) to rho_back: the emission-absorption integral of the TF
// (from its control points, its opacity per opacity_unit_distance) along the ramp, numerically
// in fine sub-steps. Written apart from the device's table (render/lut.h), which it checks.
glm::vec4 classify_segment(const RenderSettings& s, float rho_front, float rho_back, float length);

// MIP, MinIP and average (the depth: the first sample at the extremum, or of the average the
// first sample with density > 0).
MarchResult march_projection(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray);
// The first isosurface hit, refined (the depth: the refined hit).
MarchResult march_isosurface(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray, glm::vec3 light);

// A participating medium (--classifier media, docs/media.md; media.cpp): each sample a step of
// constant extinction, single scattering and emission, integrated exactly per RGB channel; C is
// the radiance towards the eye, A one minus the mean transmittance.
MarchResult march_media(const SampledVolume& v, const RenderSettings& s, const RaySamples& ray, glm::vec3 light);
// The Henyey-Greenstein phase function p(cos theta), normalised over the sphere (the medium
// scatters with 4 pi p, which is 1 when isotropic, as OpenVDB's VolumeRender).
double henyey_greenstein(double g, double cos_theta);

// Accumulated (C, A) of one ray through the stage of its blend mode; with `depth`, also the
// stage's depth.
glm::vec4 march_ray(const SampledVolume& v, const RenderSettings& s, glm::vec3 origin, glm::vec3 dir, glm::vec3 light,
                    float jitter, float* depth = nullptr);

// The whole image: pixels hold premultiplied colour and opacity, like the device's output.
Image render(const SampledVolume& v, const RenderSettings& s, const Camera& camera);

}  // namespace vr::reference
