// Tiled launch of render_image and the image readback.
#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "cl/launch_shape.h"
#include "render/lut.h"
#include "render/params.h"
#include "util/error.h"
#include "util/interrupt.h"

namespace vr {

DeviceRenderer::DeviceRenderer(const cl::Context& ctx) : ctx_(ctx) {}

DeviceRenderer::CompiledModes& DeviceRenderer::program_for(const RenderSettings& settings, const Camera& camera,
                                                           const DeviceVolume& volume) {
  const ProgramDefines defines = raymarch_defines(settings, camera, volume);
  auto& slot = programs_[defines.key()];
  if (!slot) {
    cl::Program program(ctx_, raymarch_program_files(), defines.list);
    cl::Kernel kernel(program, "render_image");
    slot.reset(new CompiledModes{std::move(program), std::move(kernel), nullptr});
  }
  return *slot;
}

cl::Buffer& DeviceRenderer::reuse(cl::Buffer& buffer, size_t bytes, cl_mem_flags flags, const char* what) {
  if (!buffer.get() || buffer.bytes() != bytes) buffer = cl::Buffer(ctx_, bytes, flags, what);
  return buffer;
}

void DeviceRenderer::classify_projection(const DeviceVolume& volume, Image& raw, const RenderSettings& settings,
                                         const Camera& camera) {
  if (!settings.brick || settings.blend == Blend::composite || settings.blend == Blend::isosurface)
    throw std::logic_error("classify_projection: for bricked projections only");
  const size_t pixels = raw.pixels.size();
  if (pixels != size_t(camera.width) * size_t(camera.height)) throw std::logic_error("classify_projection: image size");
  CompiledModes& modes = program_for(settings, camera, volume);
  if (!modes.classify) modes.classify = std::make_unique<cl::Kernel>(modes.program, "classify_projection");
  const gpu::RenderParams params = make_render_params(settings, camera, volume.desc());
  const std::vector<glm::vec4> lut = make_device_lut(settings);
  cl::Buffer params_buffer(ctx_, sizeof(params), CL_MEM_READ_ONLY, "render parameters");
  params_buffer.write(ctx_, &params, sizeof(params));
  cl::Buffer lut_buffer(ctx_, lut.size() * sizeof(cl_float4), CL_MEM_READ_ONLY, "transfer-function table");
  lut_buffer.write(ctx_, lut.data(), lut.size() * sizeof(cl_float4));
  cl::Buffer image(ctx_, pixels * sizeof(cl_float4), CL_MEM_READ_WRITE, "image");
  image.write(ctx_, raw.pixels.data(), pixels * sizeof(cl_float4));
  cl::Kernel& k = *modes.classify;
  k.set_arg(0, lut_buffer);
  k.set_arg(1, params_buffer);
  k.set_arg(2, image);
  const size_t global[1] = {pixels};
  cl::launch_default(ctx_, k, 1, global);
  image.read(ctx_, raw.pixels.data(), pixels * sizeof(cl_float4));
}

const cl::Buffer& DeviceRenderer::light_volume(const DeviceVolume& volume, const RenderSettings& settings,
                                               const gpu::RenderParams& p) {
  const auto& g = p.light_grid;
  const ProgramDefines defines = light_volume_defines(settings, volume);
  char numbers[512];
  std::snprintf(numbers, sizeof(numbers), "%llu %d %d %d %a %a %a %a %a %a %a %a %a %a %a %a %a %a", volume.serial(),
                g.dims.s[0], g.dims.s[1], g.dims.s[2], double(p.light_position.s[0]), double(p.light_position.s[1]),
                double(p.light_position.s[2]), double(p.light_direction.s[0]), double(p.light_direction.s[1]),
                double(p.light_direction.s[2]), double(p.shadow_dt), double(p.kappa), double(p.clip_min.s[0]),
                double(p.clip_min.s[1]), double(p.clip_min.s[2]), double(p.clip_max.s[0]), double(p.clip_max.s[1]),
                double(p.clip_max.s[2]));
  const std::string key = defines.key() + numbers;
  if (light_volume_key_ == key) return light_volume_;
  if (!light_builder_ || light_builder_key_ != defines.key()) {
    cl::Program program(ctx_, {"shared_types.h", "common.cl", "macrocell.cl"}, defines.list);
    cl::Kernel kernel(program, "build_light_volume");
    light_builder_.reset(new CompiledModes{std::move(program), std::move(kernel), nullptr});
    light_builder_key_ = defines.key();
  }
  const size_t cells = size_t(g.dims.s[0]) * size_t(g.dims.s[1]) * size_t(g.dims.s[2]);
  light_volume_ = cl::Buffer(ctx_, cells * sizeof(float), CL_MEM_READ_WRITE, "light volume");
  cl::Buffer params(ctx_, sizeof(p), CL_MEM_READ_ONLY, "render parameters");
  params.write(ctx_, &p, sizeof(p));
  cl::Kernel& k = light_builder_->kernel;
  k.set_arg(0, volume.volume_buffer());
  k.set_arg(1, params);
  k.set_arg(2, light_volume_);
  const std::array<cl_mem, VR_BRICK_MAX_PAGES> pages = brick_page_args(volume);
  for (cl_uint i = 0; pages[0] && i < VR_BRICK_MAX_PAGES; ++i) k.set_arg(3 + i, pages[i]);
  const size_t global[3] = {size_t(g.dims.s[0]), size_t(g.dims.s[1]), size_t(g.dims.s[2])};
  cl_event ev = nullptr;
  cl::launch_default(ctx_, k, 3, global, &ev);
  times_.light_volume_ms = cl::event_milliseconds(ev);
  light_volume_key_ = key;
  return light_volume_;
}

const cl::Buffer& DeviceRenderer::preintegration_table(const RenderSettings& s, const std::vector<glm::vec4>& lut) {
  if (preint_table_.get() && preint_lut_ == lut && preint_dt_ == s.dt && preint_unit_ == s.opacity_unit_distance)
    return preint_table_;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<glm::vec4> table = make_preintegration_table(s);
  times_.preintegration_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  preint_table_ = cl::Buffer(ctx_, table.size() * sizeof(cl_float4), CL_MEM_READ_ONLY, "pre-integration table");
  cl_event ev = nullptr;
  preint_table_.write(ctx_, table.data(), table.size() * sizeof(cl_float4), &ev);
  times_.upload_ms += cl::event_milliseconds(ev);
  preint_lut_ = lut;
  preint_dt_ = s.dt;
  preint_unit_ = s.opacity_unit_distance;
  return preint_table_;
}

Image DeviceRenderer::render(const DeviceVolume& volume, const RenderSettings& settings, const Camera& camera) {
  times_ = FrameTimes{};
  const FrameInputs in = frame_inputs(volume, settings, camera);
  const RenderImageArgs args = upload_frame(volume, settings, in, size_t(camera.width) * size_t(camera.height));
  cl::Kernel& kernel = program_for(settings, camera, volume).kernel;
  bind_render_image_args(kernel, render_image_build(settings, volume), args);
  launch_tiles(kernel, camera.width, camera.height);
  return read_back(camera.width, camera.height, settings.depth);
}

DeviceRenderer::FrameInputs DeviceRenderer::frame_inputs(const DeviceVolume& volume, const RenderSettings& settings,
                                                         const Camera& camera) const {
  FrameInputs in{make_render_params(settings, camera, volume.desc()), make_device_lut(settings)};
  if (volume.storage() == Storage::bricks) set_brick_params(in.params, volume.brick_grid(), volume.brick_layout());
  in.params.tf_zero_below =
      settings.classifier == Classifier::tf ? tf_zero_below(in.lut) : -std::numeric_limits<float>::infinity();
  // --preintegrate: a segment's lookup reaches the table entries one step above its densities
  // (kernels/preintegrate.cl), so the bound drops by two of the table's steps.
  if (settings.preintegrate && std::isfinite(in.params.tf_zero_below)) {
    const float steps = float(VR_PREINT_SIZE - 1);
    in.params.tf_zero_below = (std::floor(in.params.tf_zero_below * steps) - 1.0f) / steps;
  }
  // Empty-space skipping: compositing only (projections need every sample); with
  // --preintegrate not with nearest interpolation, whose density jumps between samples so that
  // a segment's ramp leaves the value ranges of the cells it crosses.
  in.skipping = settings.empty_space_skipping && settings.blend == Blend::composite &&
                !(settings.preintegrate && settings.interp == Interp::nearest);
  const glm::ivec3 cells = volume.macrocell_grid();
  in.params.macro_dims = {{cells.x, cells.y, cells.z, in.skipping ? kMacrocellSize : 0}};
  return in;
}

RenderImageArgs DeviceRenderer::upload_frame(const DeviceVolume& volume, const RenderSettings& settings,
                                             const FrameInputs& in, size_t pixels) {
  RenderImageArgs a;
  LeapCodeCache::Cost leap_cost;
  a.macro_leap_codes = leap_codes_.codes(ctx_, volume, settings, in.skipping, in.lut, &leap_cost).get();
  times_.leap_codes_ms = leap_cost.host_ms;
  times_.upload_ms += leap_cost.upload_ms;
  if (settings.shadows == Shadows::volume) {
    a.light_volume = light_volume(volume, settings, in.params).get();
  } else {
    if (!dummy_light_buffer_.get()) {
      const float dummy_light = 1.0f;
      dummy_light_buffer_ = cl::Buffer(ctx_, sizeof(float), CL_MEM_READ_ONLY, "light volume");
      dummy_light_buffer_.write(ctx_, &dummy_light, sizeof(float));
    }
    a.light_volume = dummy_light_buffer_.get();
  }
  cl_event ev = nullptr;
  const cl::Buffer& params = reuse(params_buffer_, sizeof(in.params), CL_MEM_READ_ONLY, "render parameters");
  params.write(ctx_, &in.params, sizeof(in.params), &ev);
  times_.upload_ms += cl::event_milliseconds(ev);
  a.params = params.get();
  a.image = reuse(image_buffer_, pixels * sizeof(cl_float4), CL_MEM_WRITE_ONLY, "image").get();
  a.sample_counts = reuse(count_buffer_, pixels * sizeof(cl_uint2), CL_MEM_WRITE_ONLY, "sample counts").get();
  const cl::Buffer& lut =
      reuse(lut_buffer_, in.lut.size() * sizeof(cl_float4), CL_MEM_READ_ONLY, "transfer-function table");
  lut.write(ctx_, in.lut.data(), in.lut.size() * sizeof(cl_float4), &ev);
  times_.upload_ms += cl::event_milliseconds(ev);
  a.lut = lut.get();

  a.volume_buffer = volume.volume_buffer().get();
  // On the fly or with bricks, the gradient argument is unused: any valid buffer will do.
  const bool dense_gradients = volume.gradient_storage() == GradientStorage::stored && volume.storage() == Storage::dense;
  a.gradient_density = dense_gradients ? volume.gradient_density().get() : a.volume_buffer;
  if (settings.preintegrate) a.preint_table = preintegration_table(settings, in.lut).get();
  if (settings.depth) a.depth_out = reuse(depth_buffer_, pixels * sizeof(cl_float), CL_MEM_WRITE_ONLY, "depth").get();
  if (volume.density_fetch() == DensityFetch::image) a.density_image = volume.density_image().get();
  a.pages = brick_page_args(volume);
  if (settings.classifier == Classifier::media) {
    const std::string& name = settings.media.emission;
    if (!name.empty()) {
      const DeviceVolume::DeviceChannel* channel = volume.channel(name);
      if (!channel)
        throw InputError("--emission " + name + ": channels are on the device with dense storage only (--storage dense)");
      a.emission_values = channel->values.get();
    }
    if (volume.color_left_out())
      throw InputError("--classifier media: the volume's colour is on the device with dense storage only (--storage dense)");
    a.albedo_tint = volume.color().get();
  }
  return a;
}

void DeviceRenderer::launch_tiles(const cl::Kernel& kernel, int W, int H) {
  // The work-group shape: the one asked for, or the default for this kernel on this device, cut
  // to what they allow (cl/launch_shape.h).
  const cl::LaunchLimits limits = cl::query_launch_limits(ctx_, kernel);
  const std::array<size_t, 3> shape = local_[0] > 0 ? cl::choose_local_size(limits, {local_[0], local_[1], 1})
                                                    : cl::default_local_size(limits, 2);
  last_local_ = {shape[0], shape[1]};
  last_kernel_work_group_ = limits.kernel_work_group;

  const int tiles_x = (W + tile_ - 1) / tile_, tiles_y = (H + tile_ - 1) / tile_;
  const int total = tiles_x * tiles_y;
  Progress progress("rendering: tile", total,
                    progress_threshold_ > 0 && total > progress_threshold_ ? progress_mode_ : ProgressMode::never);
  for (int ty = 0; ty < tiles_y; ++ty)
    for (int tx = 0; tx < tiles_x; ++tx) {
      throw_if_interrupted();
      // Global offsets place the tile; the kernel guards pixels beyond the image.
      const size_t offset[2] = {size_t(tx) * size_t(tile_), size_t(ty) * size_t(tile_)};
      const size_t global[2] = {size_t(std::min(tile_, W - tx * tile_)), size_t(std::min(tile_, H - ty * tile_))};
      cl_event ev = nullptr;
      kernel.launch(ctx_, 2, global, shape.data(), &ev, offset);
      times_.kernel_ms += cl::event_milliseconds(ev);
      ++times_.tiles;
      progress.update(times_.tiles);
    }
}

Image DeviceRenderer::read_back(int W, int H, bool depth) {
  const size_t pixels = size_t(W) * size_t(H);
  Image img(W, H);
  cl_event ev = nullptr;
  image_buffer_.read(ctx_, img.pixels.data(), pixels * sizeof(cl_float4), &ev);
  times_.readback_ms += cl::event_milliseconds(ev);
  if (depth) {
    img.depth.resize(pixels);
    depth_buffer_.read(ctx_, img.depth.data(), pixels * sizeof(cl_float), &ev);
    times_.readback_ms += cl::event_milliseconds(ev);
  }
  counts_.resize(pixels);
  count_buffer_.read(ctx_, counts_.data(), pixels * sizeof(cl_uint2), &ev);
  times_.readback_ms += cl::event_milliseconds(ev);
  for (const auto& c : counts_) {
    times_.primary_samples += c.s[0];
    times_.shadow_samples += c.s[1];
  }
  return img;
}

}  // namespace vr
