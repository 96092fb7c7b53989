// One frame from a volume, on either backend: gradient preprocessing plus the ray march.
// The commands (`render`, `compare`, `bench`) and the tests all go through here.
#pragma once
#include <string>

#include "cl/runtime.h"
#include "image/image.h"
#include "scene/settings.h"
#include "volume/volume.h"

namespace vr {

// Scalar reference on the host thread.
Image render_frame_reference(const Volume& volume, const RenderSettings& settings, const Camera& camera);

// OpenCL on the given context.
Image render_frame_device(const cl::Context& ctx, const Volume& volume, const RenderSettings& settings,
                          const Camera& camera);

}  // namespace vr
