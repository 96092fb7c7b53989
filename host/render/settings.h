// Render settings: everything besides the volume and the camera that decides an image, in world
// units. One struct for both backends, so device and reference render the same scene.
#pragma once
#include <optional>

#include <glm/glm.hpp>

#include "render/camera.h"

namespace vr {

enum class Interp { nearest, trilinear };
enum class Composite { forward, backward };
enum class Shadows { none, rays };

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
  float ambient = 0.05f;
  int shininess = 32;
  float kappa = 5.0f;
  // Forward compositing stops once the accumulated opacity reaches this; >= 1 disables.
  float early_termination = 1.0f;
  // Point light: absolute position, or camera position + offset (follows the camera).
  std::optional<glm::vec3> light_position;
  glm::vec3 light_offset{0.0f, 5.0f, 0.0f};
  glm::vec3 light_color{1.0f};
  CameraSpec camera;
};

// Largest accepted image side and samples per ray; larger requests are refused (InputError)
// before any work, so a typo cannot start a render that runs for hours.
constexpr int kMaxImageSide = 16384;
constexpr long long kMaxSamplesPerRay = 1 << 20;

// Throws InputError for invalid values (non-positive sizes or steps, too many samples, ...).
void validate(const RenderSettings& settings, const Volume& volume);

// World position of the light for a camera.
glm::vec3 light_position(const RenderSettings& settings, const Camera& camera);

// The kernel parameter block for a scene.
gpu::RenderParams make_render_params(const RenderSettings& settings, const Camera& camera, const gpu::VolumeDesc& volume);

}  // namespace vr
