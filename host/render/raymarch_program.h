// The ray-march program as the host builds it: its kernel files in their documented order, the
// #defines of a build and the key that names it, and render_image's parameters, the one copy of
// the kernel's signature on the host (argument binding goes through it, and tests check it
// against the compiled kernel's own argument names).
#pragma once
#include <array>
#include <string>
#include <utility>
#include <vector>

#include "cl/runtime.h"
#include "render/device_volume.h"
#include "render/params.h"
#include "scene/camera.h"
#include "scene/settings.h"

namespace vr {

// shared_types.h, common.cl, ray_sample.cl, preintegrate.cl, the three stages, raymarch.cl (kernels/ray_sample.cl
// says why every program holds all three stages).
const std::vector<std::string>& raymarch_program_files();

// A program's #define lines in order, and the key that tells one build from another: the one
// place a key is made, for every program the renderer caches.
struct ProgramDefines {
  std::vector<std::pair<std::string, std::string>> list;
  std::string key() const;
};

// render_image's build for a scene and a device volume: mode_defines (render/params.h) and, for a
// paged brick atlas, VR_BRICK_PAGED.
ProgramDefines raymarch_defines(const RenderSettings& settings, const Camera& camera, const DeviceVolume& volume);
// build_light_volume's build (kernels/macrocell.cl): one per storage and gradient layout, light
// kind, and what the grid holds (transmittance, or the optical depth under media).
ProgramDefines light_volume_defines(const RenderSettings& settings, const DeviceVolume& volume);

// Which optional parameters a build of render_image declares.
struct RenderImageBuild {
  bool depth = false;          // VR_MODE_DEPTH: depth_out
  bool density_image = false;  // VR_DENSITY_IMAGE: density_image
  bool brick_pages = false;    // VR_BRICK_PAGED: page0 .. page7
  bool preintegrated = false;  // VR_MODE_PREINTEGRATE: preint_table
  bool emission = false;       // VR_MEDIA_EMISSION: emission_values
  bool tint = false;           // VR_MEDIA_TINT: albedo_tint
};
RenderImageBuild render_image_build(const RenderSettings& settings, const DeviceVolume& volume);

// The values of render_image's parameters for one frame.
struct RenderImageArgs {
  cl_mem volume_buffer = nullptr, gradient_density = nullptr, lut = nullptr, macro_leap_codes = nullptr,
         light_volume = nullptr, params = nullptr, image = nullptr, sample_counts = nullptr;
  cl_mem depth_out = nullptr, density_image = nullptr, preint_table = nullptr, emission_values = nullptr,
         albedo_tint = nullptr;
  std::array<cl_mem, VR_BRICK_MAX_PAGES> pages{};
};

// The page parameters of a paged brick atlas (page0 .. page7 of render_image and
// build_light_volume): the pages, those past the last one repeating it (never read); all null
// when the atlas is one buffer.
std::array<cl_mem, VR_BRICK_MAX_PAGES> brick_page_args(const DeviceVolume& volume);

// One parameter: its name in kernels/raymarch.cl, the builds that declare it, its value.
struct RenderImageParam {
  enum class In { every_build, depth, density_image, brick_pages, preintegrated, emission, tint };
  const char* name;
  In in;
  cl_mem (*value)(const RenderImageArgs&);
};
// In the kernel's order.
const std::vector<RenderImageParam>& render_image_params();
// The names a build declares, in order (what the kernel's argument info must list).
std::vector<std::string> render_image_param_names(const RenderImageBuild& build);
// Sets every parameter the build declares, by position from the table; a missing value is a
// logic error (it would shift nothing, but read a null buffer).
void bind_render_image_args(cl::Kernel& kernel, const RenderImageBuild& build, const RenderImageArgs& args);

}  // namespace vr
