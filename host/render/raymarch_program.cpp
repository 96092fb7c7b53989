// The ray-march program's files, defines and parameter table (raymarch_program.h).
#include "render/raymarch_program.h"

#include <algorithm>
#include <stdexcept>

namespace vr {

const std::vector<std::string>& raymarch_program_files() {
  static const std::vector<std::string> files = {"shared_types.h",       "common.cl",          "ray_sample.cl",
                                                 "preintegrate.cl",      "march_composite.cl",   "march_projection.cl", "march_isosurface.cl",
                                                 "march_media.cl",       "raymarch.cl"};
  return files;
}

std::string ProgramDefines::key() const {
  std::string key;
  for (const auto& [name, value] : list) key += name + "=" + value + ";";
  return key;
}

namespace {
// A brick atlas in pages is another build of the kernels (VR_BRICK_PAGED: they read it through
// the pages' arguments, kernels/common.cl).
bool paged(const DeviceVolume& volume) {
  return volume.storage() == Storage::bricks && volume.brick_layout().pages > 0;
}

// A medium tinted by the volume's colour (VR_MEDIA_TINT), which only dense storage carries.
bool tinted(const RenderSettings& settings, const DeviceVolume& volume) {
  return settings.classifier == Classifier::media && volume.color().get() != nullptr;
}
}  // namespace

ProgramDefines raymarch_defines(const RenderSettings& settings, const Camera& camera, const DeviceVolume& volume) {
  ProgramDefines d{mode_defines(settings, camera, volume.gradient_storage(), volume.density_fetch(), volume.storage())};
  if (paged(volume)) d.list.emplace_back("VR_BRICK_PAGED", "1");
  if (tinted(settings, volume)) d.list.emplace_back("VR_MEDIA_TINT", "1");
  return d;
}

ProgramDefines light_volume_defines(const RenderSettings& settings, const DeviceVolume& volume) {
  ProgramDefines d{{{"VR_MODE_STORAGE", std::to_string(mode_define(volume.storage()))},
                    {"VR_MODE_GRADIENTS", std::to_string(mode_define(volume.gradient_storage()))},
                    {"VR_LIGHT_DIRECTIONAL", settings.light_direction ? "1" : "0"},
                    // Media's extinction is RGB: the grid holds the optical depth (macrocell.cl).
                    {"VR_LIGHT_OPTICAL_DEPTH", settings.classifier == Classifier::media ? "1" : "0"}}};
  if (paged(volume)) d.list.emplace_back("VR_BRICK_PAGED", "1");
  return d;
}

RenderImageBuild render_image_build(const RenderSettings& settings, const DeviceVolume& volume) {
  return {settings.depth,
          volume.density_fetch() == DensityFetch::image,
          paged(volume),
          settings.preintegrate,
          settings.classifier == Classifier::media && !settings.media.emission.empty(),
          tinted(settings, volume)};
}

std::array<cl_mem, VR_BRICK_MAX_PAGES> brick_page_args(const DeviceVolume& volume) {
  std::array<cl_mem, VR_BRICK_MAX_PAGES> args{};
  const std::vector<cl::Buffer>& pages = volume.brick_pages();
  for (size_t i = 0; !pages.empty() && i < args.size(); ++i) args[i] = pages[std::min(i, pages.size() - 1)].get();
  return args;
}

const std::vector<RenderImageParam>& render_image_params() {
  using In = RenderImageParam::In;
  using A = const RenderImageArgs&;
  static const std::vector<RenderImageParam> params = {
      {"volume_buffer", In::every_build, [](A a) { return a.volume_buffer; }},
      {"gradient_density", In::every_build, [](A a) { return a.gradient_density; }},
      {"lut", In::every_build, [](A a) { return a.lut; }},
      {"macro_leap_codes", In::every_build, [](A a) { return a.macro_leap_codes; }},
      {"light_volume", In::every_build, [](A a) { return a.light_volume; }},
      {"P", In::every_build, [](A a) { return a.params; }},
      {"image", In::every_build, [](A a) { return a.image; }},
      {"sample_counts", In::every_build, [](A a) { return a.sample_counts; }},
      {"depth_out", In::depth, [](A a) { return a.depth_out; }},
      {"preint_table", In::preintegrated, [](A a) { return a.preint_table; }},
      {"emission_values", In::emission, [](A a) { return a.emission_values; }},
      {"albedo_tint", In::tint, [](A a) { return a.albedo_tint; }},
      {"density_image", In::density_image, [](A a) { return a.density_image; }},
      {"page0", In::brick_pages, [](A a) { return a.pages[0]; }},
      {"page1", In::brick_pages, [](A a) { return a.pages[1]; }},
      {"page2", In::brick_pages, [](A a) { return a.pages[2]; }},
      {"page3", In::brick_pages, [](A a) { return a.pages[3]; }},
      {"page4", In::brick_pages, [](A a) { return a.pages[4]; }},
      {"page5", In::brick_pages, [](A a) { return a.pages[5]; }},
      {"page6", In::brick_pages, [](A a) { return a.pages[6]; }},
      {"page7", In::brick_pages, [](A a) { return a.pages[7]; }},
  };
  static_assert(VR_BRICK_MAX_PAGES == 8, "render_image_params lists page0 .. page7");
  return params;
}

namespace {
bool declared(const RenderImageParam& p, const RenderImageBuild& build) {
  switch (p.in) {
    case RenderImageParam::In::every_build: return true;
    case RenderImageParam::In::depth: return build.depth;
    case RenderImageParam::In::density_image: return build.density_image;
    case RenderImageParam::In::brick_pages: return build.brick_pages;
    case RenderImageParam::In::preintegrated: return build.preintegrated;
    case RenderImageParam::In::emission: return build.emission;
    case RenderImageParam::In::tint: return build.tint;
  }
  return false;
}
}  // namespace

std::vector<std::string> render_image_param_names(const RenderImageBuild& build) {
  std::vector<std::string> names;
  for (const RenderImageParam& p : render_image_params())
    if (declared(p, build)) names.emplace_back(p.name);
  return names;
}

void bind_render_image_args(cl::Kernel& kernel, const RenderImageBuild& build, const RenderImageArgs& args) {
  cl_uint index = 0;
  for (const RenderImageParam& p : render_image_params()) {
    if (!declared(p, build)) continue;
    const cl_mem value = p.value(args);
    if (!value) throw std::logic_error(std::string("render_image: no value for parameter ") + p.name);
    kernel.set_arg(index++, value);
  }
}

}  // namespace vr
