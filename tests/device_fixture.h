// One OpenCL context for every device test in the process, chosen like the executable chooses
// (VOLRENDER_PLATFORM / VOLRENDER_DEVICE, else first GPU, else first CPU). Without a device the
// device tests FAIL with a message: opt out explicitly with `ctest -LE device`.
#pragma once
#include <string>
#include <vector>

#include "cl/runtime.h"
#include "image/image.h"
#include "scene/settings.h"
#include "volume/volume.h"

namespace vr::test {

const cl::Context& device_context();

// The ray-march program's files (render/raymarch_program.h) and then kernels/test_entry.cl: the
// test-entry kernels reach every function of the ray march.
std::vector<std::string> test_entry_files();

// Default settings, but densities always from the buffer, interpolated in code as the reference
// does: the device-vs-reference tests check the mathematics on every device. (`automatic` picks a
// 3-D image on GPUs, whose filter may quantise weights to 8 bits; that path has its own test.)
inline RenderSettings buffer_fetch_settings() {
  RenderSettings s;
  s.density_fetch = DensityFetch::buffer;
  return s;
}

// One frame through the Backend seam, the volume prepared for it alone (validates the settings).
Image render_device(const cl::Context& ctx, const Volume& volume, const RenderSettings& settings, const Camera& camera);
Image render_reference(const Volume& volume, const RenderSettings& settings, const Camera& camera);

// Sum of every channel of every pixel: the report classifier's opacities are tiny (often clamped
// to 0), its colours are not, so "the image is not empty" looks at both.
inline double channel_sum(const Image& img) {
  double t = 0;
  for (const auto& p : img.pixels) t += double(p.x) + double(p.y) + double(p.z) + double(p.w);
  return t;
}

}  // namespace vr::test
