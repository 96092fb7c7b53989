// Render settings: everything besides the volume and the camera that decides an image, in world
// units. One struct for both backends, so device and reference render the same scene.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "render/camera.h"
#include "render/transfer_function.h"

namespace vr {

enum class Interp { nearest, trilinear };
enum class Composite { forward, backward };
enum class Shadows { none, rays, volume };
enum class Classifier { report, tf };
enum class Blend { composite, mip, minip, average, isosurface };
// Where shading gradients come from on the device: stored per voxel (float gradient packed with
// the density, 20 bytes a voxel with the density buffer), or computed from the density at each
// shaded sample (4 bytes a voxel: a 512^3 volume in 512 MiB). `automatic` stores them when that
// fits the device (see resolve_gradient_storage).
enum class GradientStorage { automatic, stored, on_the_fly };
// Where primary-ray densities are read from: the float buffer with trilinear interpolation in
// code, or a 3-D image through the device's sampler (texture filtering on GPUs; 8-bit filter
// weights on many of them). `automatic`: an image on GPUs that support CL_R/CL_FLOAT 3-D images,
// the buffer elsewhere (on PoCL's CPU device images are emulated and slower: `volrender bench
// --density-fetch image` measures it).
enum class DensityFetch { automatic, buffer, image };

// A clipping plane pair: keep world coordinates in [min, max] along one axis.
struct ClipRange {
  int axis = 0;  // 0 = x, 1 = y, 2 = z
  float min = 0, max = 0;
};

struct RenderSettings {
  int width = 512, height = 512;
  Interp interp = Interp::trilinear;
  Composite composite = Composite::forward;
  Shadows shadows = Shadows::none;
  float dt = 0.005f;         // primary step
  float shadow_dt = 0.05f;   // shadow-ray step
  // The report's classifier (section 2.3) and shadows (2.6).
  float gain = 5.0f;
  float gradient_boost = 0.05f;
  // The gradient norm the boost and --gradient-opacity divide by: > 0 fixes it (one value for a
  // whole time series, or to compare volumes); 0 uses the volume's own largest norm.
  float gradient_max = 0.0f;
  float ambient = 0.05f;
  int shininess = 32;
  float kappa = 5.0f;
  // Forward compositing stops once the accumulated opacity reaches this, in (0, 1]; 1 disables it
  // (an opacity of 1 leaves nothing for later samples to add).
  float early_termination = 0.99f;
  // Composite blending jumps over macrocells whose samples cannot contribute (conservative:
  // the image does not change).
  bool empty_space_skipping = true;
  GradientStorage gradients = GradientStorage::automatic;
  DensityFetch density_fetch = DensityFetch::automatic;
  // --shadows volume: the light grid has the volume's dims, each capped at this.
  int light_volume_max_dim = 256;
  // Point light: absolute position, or camera position + offset (follows the camera); the
  // headlight sits at the camera.
  std::optional<glm::vec3> light_position;
  glm::vec3 light_offset{0.0f, 5.0f, 0.0f};
  bool headlight = false;
  glm::vec3 light_color{1.0f};
  CameraSpec camera;

  // The tf classifier: a 1D transfer function over mapped density, opacity-corrected per step:
  // a = 1 - (1 - a_tf)^(dt / opacity_unit_distance) (VTK's unit distance convention).
  Classifier classifier = Classifier::report;
  std::shared_ptr<const TransferFunction> tf;
  float opacity_unit_distance = 0.005f;
  int lut_size = kDefaultLutSize;
  // Shading of the tf classifier and the isosurface (VTK's volume property terms).
  float diffuse = 0.7f, specular = 0.2f;
  int specular_power = 10;
  bool shading = true, two_sided = true, gradient_opacity = false;

  Blend blend = Blend::composite;
  float iso_value = 0.5f;  // mapped density units, like TF densities
  bool jitter = false;
  int frame_index = 0;
  std::vector<ClipRange> clips;
};

// Largest accepted image side and samples per ray; larger requests are refused (InputError)
// before any work, so a typo cannot start a render that runs for hours.
constexpr int kMaxImageSide = 16384;
constexpr long long kMaxSamplesPerRay = 1 << 20;

// Throws InputError for invalid values (non-positive sizes or steps, too many samples, ...).
void validate(const RenderSettings& settings, const Volume& volume);

// World position of the light for a camera.
glm::vec3 light_position(const RenderSettings& settings, const Camera& camera);

// Cuts a box by the clipping planes. The result may be empty (min > max on some axis: disjoint
// intervals, or an interval outside the box); both slab tests treat such a box as missed, so the
// image is the background, never the interval swapped.
void clip_box(const std::vector<ClipRange>& clips, glm::vec3& box_min, glm::vec3& box_max);

// The opacity of a TF value after correction for the step: 1 - (1 - a)^(dt / unit distance).
float corrected_opacity(float alpha, float dt, float unit_distance);

// The device lookup table, lut_size entries over density [0,1]: for the tf classifier the TF,
// its opacity corrected for dt when compositing (projections use the TF's own opacity); for the
// report's classifier exp(-density dt) in .x.
std::vector<glm::vec4> make_device_lut(const RenderSettings& settings);

// A density below which the table's lookup (kernels/raymarch.cl, tf_lookup) gives zero opacity
// exactly: both entries it mixes lie in the table's run of leading zero opacities, with half an
// entry of margin for rounding; -inf when that run is shorter than two entries.
float tf_zero_below(const std::vector<glm::vec4>& lut);

// Macrocell edge in voxel steps for empty-space skipping. With distance leaps (raymarch.cl)
// 8 measured best: kernel instructions at 256x256 (scripts/kernel_instructions.sh) on the VTK
// peer scene 170/168/188 M for 4/8/16, default plume 110/117/136 M; 4 makes the host's
// distance transform 8x larger for no gain.
constexpr int kMacrocellSize = 8;

// Macrocell grid dims for a volume (at least 1 per axis).
glm::ivec3 macrocell_dims(glm::ivec3 volume_dims);

// Dims of the light transmittance grid for a volume.
glm::ivec3 light_grid_dims(const RenderSettings& settings, glm::ivec3 volume_dims);

// The program defines of a scene: the VR_MODE_* switches of raymarch.cl and the integer Phong
// exponents (compiled in so the power unrolls).
// `gradients` and `fetch` are the volume's resolved layout (never automatic).
std::vector<std::pair<std::string, std::string>> mode_defines(const RenderSettings& settings, const Camera& camera,
                                                              GradientStorage gradients, DensityFetch fetch);

// The kernel parameter block for a scene.
gpu::RenderParams make_render_params(const RenderSettings& settings, const Camera& camera, const gpu::VolumeDesc& volume);

}  // namespace vr
