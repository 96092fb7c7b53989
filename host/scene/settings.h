// Render settings: everything besides the volume and the camera that decides an image, in world
// units. One struct for both backends, so device and reference render the same scene. The scene
// layer describes a rendering and validates it; what either backend derives from it (rays, the
// TF table, the clip box, the light position) each backend derives itself (render/params.h for
// the device, host/reference/ for the reference).
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/camera.h"
#include "scene/modes.h"
#include "scene/transfer_function.h"

namespace vr {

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
  Storage storage = Storage::automatic;  // dense or bricks on the device (with image fetch: dense only)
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
  // Pre-integrated classification (tf + composite): each ray segment between two samples is
  // classified from a table over (front, back) density, the TF integrated along the linear
  // density ramp between them (docs/transfer-functions.md).
  bool preintegrate = false;

  // --classifier media (docs/media.md): a participating medium of extinction
  // sigma_t = density * (absorb + scatter) per world unit, per RGB channel; single scattering of
  // the light with a Henyey-Greenstein phase (4 pi p = 1 for g = 0), `ambient` as in-scattered
  // white radiance, the shadows' extinction sigma_t too (kappa does not apply); emission from a
  // channel: t = clamp((value - lo) / (hi - lo), 0, 1) emits scale * t * colour(t) per world unit,
  // the colour a colormap preset's at t or, for "blackbody", the chromaticity of
  // K0 + t (K1 - K0) kelvin in linear sRGB at luminance 1.
  struct Media {
    glm::vec3 absorb{1.0f}, scatter{9.0f};
    float phase_g = 0.0f;
    std::string emission;  // the channel that emits; empty: none
    glm::vec2 emission_range{0.0f, 1.0f};
    std::string emission_map = "blackbody";  // or a colormap preset's name
    glm::vec2 blackbody_kelvin{800.0f, 2500.0f};
    float emission_scale = 1.0f;
  } media;
  // --light-dir: a directional light arriving from this direction (a unit vector towards the
  // light) instead of the point light; for every classifier.
  std::optional<glm::vec3> light_direction;

  Blend blend = Blend::composite;
  float iso_value = 0.5f;  // mapped density units, like TF densities
  bool jitter = false;
  int frame_index = 0;
  std::vector<ClipRange> clips;
  // A depth per pixel as well (Image::depth, docs/conventions.md); compositing takes the first
  // sample where the accumulated opacity reaches depth_threshold.
  bool depth = false;
  float depth_threshold = 0.5f;

  // Sort-last bricks (volrender-mpi --distribute bricks; the device backend only): the volume
  // given to prepare() is one brick (plus ghost layers) of a whole volume whose box is
  // whole_min..whole_max, and this process takes the samples of the whole volume's rays that lie
  // in own_min <= p < own_max (VR_BRICK_UNBOUNDED at the whole volume's faces). Projections then
  // produce their raw value per pixel (DeviceRenderer::classify_projection).
  // lo: the whole grid's index of the brick's voxel 0 (its samples take whole-grid coordinates).
  struct Brick {
    glm::vec3 whole_min{0.0f}, whole_max{0.0f}, own_min{0.0f}, own_max{0.0f};
    glm::ivec3 lo{0};
  };
  std::optional<Brick> brick;
};

// Largest accepted image side and samples per ray; larger requests are refused (InputError)
// before any work, so a typo cannot start a render that runs for hours.
constexpr int kMaxImageSide = 16384;
constexpr long long kMaxSamplesPerRay = 1 << 20;

// Throws InputError for invalid values (non-positive sizes or steps, too many samples, ...).
void validate(const RenderSettings& settings, const Volume& volume);

}  // namespace vr
