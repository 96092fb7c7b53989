// The seam between a scene and what renders it: prepare a volume once, then render frames of it
// to premultiplied float RGBA. Two implementations, DeviceBackend (render/device_backend.h: the
// OpenCL kernels) and reference::ReferenceBackend (reference/reference_backend.h: the scalar C++
// code); the commands and the tests choose one (app/options.h make_backend) and use only this.
// A caller that also needs what only a device has gets the device side typed where the backend
// is made (app/options.h choose_backend), so nothing asks a Backend what it is.
//
// A Frame carries what every backend produces for every pixel; an output that only some renders
// need goes into RenderSettings (the request) and the Frame (the result), implemented by both
// backends, so device and reference stay comparable on all of it. The per-pixel depth
// (RenderSettings::depth) travels with the colour in Frame::rgba's Image::depth, so encoders get
// colour and Z together; the ray interval and sub-box of bricked rendering come the same way.
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "image/image.h"
#include "scene/camera.h"
#include "scene/settings.h"
#include "volume/volume.h"

namespace vr {

// Samples a frame processed, counted alike by both backends: primary-ray samples visited and
// shadow-ray samples (or light-volume lookups) taken.
struct SampleTotals {
  unsigned long long primary = 0, shadow = 0;
};

struct Frame {
  Image rgba;  // premultiplied linear colour and accumulated opacity, row 0 at the top, unclamped; depth if asked
  SampleTotals samples;
};

class Backend {
 public:
  virtual ~Backend() = default;
  // "reference", or the device and its platform.
  virtual std::string description() const = 0;
  // Preprocesses `volume` (gradients, their largest norm, device upload) for the frames that
  // follow; `settings` chooses the layout (gradients stored or on the fly, density fetch). The
  // volume must stay alive until the next prepare().
  virtual void prepare(const Volume& volume, const RenderSettings& settings) = 0;
  // Of the prepared volume: its largest gradient norm (world units), and per voxel the packed
  // (gx, gy, gz, density) the shading reads (x-fastest).
  virtual float max_gradient_norm() const = 0;
  virtual std::vector<glm::vec4> gradient_density() const = 0;
  // One frame of the prepared volume. Validates the settings against it (InputError).
  virtual Frame render(const RenderSettings& settings, const Camera& camera) = 0;
};

}  // namespace vr
