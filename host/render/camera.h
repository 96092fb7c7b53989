// The pinhole camera (the convention is part of the interface, see README "Camera"):
// position P, look-at C, up U, vertical field of view, image W x H.
//   f = normalize(C - P), r = normalize(f x U), u = r x f
//   pixel (px,py), row 0 at the top, through its centre:
//   x = (2(px+0.5)/W - 1) tan(fov/2) W/H,  y = (1 - 2(py+0.5)/H) tan(fov/2)
//   dir = normalize(f + x r + y u)
#pragma once
#include <optional>

#include <glm/glm.hpp>

#include "kernels/shared_types.h"
#include "volume/volume.h"

namespace vr {

struct Camera {
  glm::vec3 position{0.0f}, look_at{0.0f, 0.0f, 1.0f}, up{0.0f, 1.0f, 0.0f};
  float fov_degrees = 45.0f;
  int width = 512, height = 512;
};

// What the user asked for; unset fields take the defaults below.
struct CameraSpec {
  std::optional<glm::vec3> position, look_at, up;
  float fov_degrees = 45.0f;
  // The report's placement: box_centre - 2.5 * (0, 0, Lz).
  bool report_camera = false;
};

// Default view: from the -z side along +z at the box centre, up +y, at the distance where the
// box's bounding sphere just fits the narrower of the two fields of view. Validates the spec and
// throws InputError for a degenerate camera (position on the look-at point, up parallel to the
// view direction, fov outside (0, 180)).
Camera make_camera(const CameraSpec& spec, const Volume& volume, int width, int height);

// Orthonormal basis (forward, right, up) of the convention above.
struct CameraBasis {
  glm::vec3 forward, right, up;
};
CameraBasis camera_basis(const Camera& camera);

gpu::CameraDesc make_camera_desc(const Camera& camera);

}  // namespace vr
