// Camera placement and validation.
#include "scene/camera.h"

#include <cmath>

#include "util/error.h"

namespace vr {

namespace {

// Rodrigues' rotation of v about the unit axis k by `degrees` (right-handed).
glm::vec3 rotate(glm::vec3 v, glm::vec3 k, float degrees) {
  const float a = glm::radians(degrees), c = std::cos(a), s = std::sin(a);
  return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1.0f - c);
}

}  // namespace

float fitted_distance(const Volume& volume, float fov_degrees, int width, int height) {
  const float radius = 0.5f * glm::length(volume.box_size());
  const float half_v = 0.5f * glm::radians(fov_degrees);
  const float half_h = std::atan(std::tan(half_v) * float(width) / float(height));
  const float half = std::min(half_v, half_h);
  return radius > 0.0f ? radius / std::sin(half) : 1.0f;
}

Camera make_camera(const CameraSpec& spec, const Volume& volume, int width, int height) {
  if (!(spec.fov_degrees > 0.0f && spec.fov_degrees < 180.0f)) throw InputError("--fov must be in (0, 180) degrees");
  if (spec.orbit() && (spec.position || spec.report_camera))
    throw InputError("--azimuth/--elevation/--distance orbit the box centre: they exclude --camera-pos and --report-camera");
  if (spec.distance && !(*spec.distance > 0.0f)) throw InputError("--distance must be positive");
  if (spec.ortho_height && !(*spec.ortho_height > 0.0f)) throw InputError("--ortho-height must be positive");
  Camera c;
  c.width = width;
  c.height = height;
  c.fov_degrees = spec.fov_degrees;
  c.projection = spec.projection;
  const glm::vec3 centre = 0.5f * (volume.box_min() + volume.box_max());
  c.look_at = spec.look_at.value_or(centre);
  c.up = spec.up.value_or(glm::vec3(0.0f, 1.0f, 0.0f));
  if (spec.position) {
    c.position = *spec.position;
  } else if (spec.report_camera) {
    c.position = centre - 2.5f * glm::vec3(0.0f, 0.0f, volume.box_size().z);
  } else if (spec.orbit()) {
    // vtkCamera: start on +z looking at the focal point, Azimuth about view-up, then Elevation
    // about the right axis (VTK rotates about -right by the angle: positive raises the camera).
    const float distance = spec.distance.value_or(fitted_distance(volume, spec.fov_degrees, width, height));
    glm::vec3 offset = distance * glm::vec3(0.0f, 0.0f, 1.0f);
    const glm::vec3 up = glm::normalize(c.up);
    offset = rotate(offset, up, spec.azimuth.value_or(0.0f));
    const glm::vec3 right = glm::normalize(glm::cross(-offset, up));
    offset = rotate(offset, -right, spec.elevation.value_or(0.0f));
    c.position = c.look_at + offset;
  } else {
    c.position = c.look_at - fitted_distance(volume, spec.fov_degrees, width, height) * glm::vec3(0.0f, 0.0f, 1.0f);
  }
  const glm::vec3 view = c.look_at - c.position;
  if (!(glm::length(view) > 0.0f)) throw InputError("camera position and look-at point coincide");
  if (!(glm::length(c.up) > 0.0f) || glm::length(glm::cross(glm::normalize(view), glm::normalize(c.up))) < 1e-6f)
    throw InputError("--up must not be zero or parallel to the view direction");
  c.ortho_half_height = spec.ortho_height ? 0.5f * *spec.ortho_height
                                          : glm::length(view) * std::tan(0.5f * glm::radians(spec.fov_degrees));
  return c;
}

}  // namespace vr
