// The pinhole camera (the convention is part of the interface, see docs/conventions.md "Camera"):
// position P, look-at C, up U, vertical field of view, image W x H.
//   f = normalize(C - P), r = normalize(f x U), u = r x f
//   pixel (px,py), row 0 at the top, through its centre:
//   x = (2(px+0.5)/W - 1) tan(fov/2) W/H,  y = (1 - 2(py+0.5)/H) tan(fov/2)
//   dir = normalize(f + x r + y u)
#pragma once
#include <optional>

#include <glm/glm.hpp>

#include "scene/modes.h"
#include "volume/volume.h"

namespace vr {

struct Camera {
  glm::vec3 position{0.0f}, look_at{0.0f, 0.0f, 1.0f}, up{0.0f, 1.0f, 0.0f};
  float fov_degrees = 45.0f;
  int width = 512, height = 512;
  Projection projection = Projection::perspective;
  // Orthographic: rays leave the plane through `position` perpendicular to the view direction,
  // pixel (px,py) at position + ortho_half_height * (x r + y u) with x, y as above without tan.
  float ortho_half_height = 0.5f;
};

// What the user asked for; unset fields take the defaults below.
struct CameraSpec {
  std::optional<glm::vec3> position, look_at, up;
  float fov_degrees = 45.0f;
  // The report's placement: box_centre - 2.5 * (0, 0, Lz).
  bool report_camera = false;
  Projection projection = Projection::perspective;
  // Orthographic view height; default: the perspective view's height at the look-at point.
  std::optional<float> ortho_height;
  // Orbit (VTK vtkCamera meaning): giving any of these starts on the +z side of the box centre at
  // `distance` (default: the fitted distance) looking at it with up +y, then Azimuth (rotate about
  // the view-up through the centre), then Elevation (about the camera's right axis).
  std::optional<float> azimuth, elevation, distance;
  bool orbit() const { return azimuth || elevation || distance; }
};

// Default view: from the -z side along +z at the box centre, up +y, at the distance where the
// box's bounding sphere just fits the narrower of the two fields of view. Validates the spec and
// throws InputError for a degenerate camera (position on the look-at point, up parallel to the
// view direction, fov outside (0, 180), orbit combined with an explicit position).
Camera make_camera(const CameraSpec& spec, const Volume& volume, int width, int height);

// The distance at which the box's bounding sphere fits the view.
float fitted_distance(const Volume& volume, float fov_degrees, int width, int height);

}  // namespace vr
