// Tiled launch of render_image and the image readback.
#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "cl/launch_shape.h"
#include "render/lut.h"
#include "render/macrocells.h"
#include "render/params.h"
#include "util/interrupt.h"

namespace vr {
namespace {

// A brick atlas in pages is another build of the kernels (VR_BRICK_PAGED: they read it through
// the pages' arguments, kernels/common.cl).
void add_page_define(std::vector<std::pair<std::string, std::string>>& defines, const DeviceVolume& volume) {
  if (volume.storage() == Storage::bricks && volume.brick_layout().pages > 0) defines.emplace_back("VR_BRICK_PAGED", "1");
}

// The VR_BRICK_MAX_PAGES page arguments from `first` on, when paged; those past the last page
// repeat it (never read).
void set_page_args(cl::Kernel& kernel, cl_uint first, const DeviceVolume& volume) {
  const std::vector<cl::Buffer>& pages = volume.brick_pages();
  if (pages.empty()) return;
  for (cl_uint p = 0; p < VR_BRICK_MAX_PAGES; ++p) kernel.set_arg(first + p, pages[std::min<size_t>(p, pages.size() - 1)]);
}

}  // namespace

DeviceRenderer::DeviceRenderer(const cl::Context& ctx) : ctx_(ctx) {}

cl::Kernel& DeviceRenderer::kernel_for(const RenderSettings& settings, const Camera& camera,
                                       const DeviceVolume& volume) {
  return program_for(settings, camera, volume).kernel;
}

DeviceRenderer::CompiledModes& DeviceRenderer::program_for(const RenderSettings& settings, const Camera& camera,
                                                           const DeviceVolume& volume) {
  auto defines = mode_defines(settings, camera, volume.gradient_storage(), volume.density_fetch(), volume.storage());
  add_page_define(defines, volume);
  std::string key;
  for (const auto& [name, value] : defines) key += name + "=" + value + ";";
  auto& slot = programs_[key];
  if (!slot) {
    cl::Program program(ctx_, {"shared_types.h", "common.cl", "raymarch.cl"}, defines);
    cl::Kernel kernel(program, "render_image");
    slot.reset(new CompiledModes{std::move(program), std::move(kernel), nullptr});
  }
  return *slot;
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

namespace {

// Occupancy flag per macrocell for the current classifier: 0 = no sample inside can contribute.
std::vector<cl_uchar> macrocell_occupancy(const DeviceVolume& volume, const RenderSettings& s,
                                          const std::vector<glm::vec4>& lut) {
  const auto& mm = volume.macrocell_min_max();
  std::vector<cl_uchar> occ(mm.size());
  for (size_t i = 0; i < mm.size(); ++i) {
    // Every sample in a cell (trilinear or nearest) takes a value within the cell's [min, max].
    const bool contributes = s.classifier == Classifier::tf ? lut_max_alpha(lut, mm[i].x, mm[i].y) > 0.0f
                                                            : mm[i].y > 0.0f;  // report: density > 0
    occ[i] = contributes ? 1 : 0;
  }
  return occ;
}

}  // namespace

const cl::Buffer& DeviceRenderer::light_volume(const DeviceVolume& volume, const gpu::RenderParams& p) {
  const auto& g = p.light_grid;
  char key[512];
  std::snprintf(key, sizeof(key), "%llu %d %d %d %a %a %a %a %a %a %a %a %a %a %a", volume.serial(),
                g.dims.s[0], g.dims.s[1], g.dims.s[2], double(p.light_position.s[0]), double(p.light_position.s[1]),
                double(p.light_position.s[2]), double(p.shadow_dt), double(p.kappa), double(p.clip_min.s[0]),
                double(p.clip_min.s[1]), double(p.clip_min.s[2]), double(p.clip_max.s[0]), double(p.clip_max.s[1]),
                double(p.clip_max.s[2]));
  if (light_volume_key_ == key) return light_volume_;
  // One builder per storage layout (bricks: per gradient layout too, which sets their slots).
  std::vector<std::pair<std::string, std::string>> defines = {
      {"VR_MODE_STORAGE", std::to_string(mode_define(volume.storage()))},
      {"VR_MODE_GRADIENTS", std::to_string(mode_define(volume.gradient_storage()))}};
  add_page_define(defines, volume);
  std::string builder_key;
  for (const auto& [name, value] : defines) builder_key += name + "=" + value + ";";
  if (!light_builder_ || light_builder_key_ != builder_key) {
    cl::Program program(ctx_, {"shared_types.h", "common.cl", "macrocell.cl"}, defines);
    cl::Kernel kernel(program, "build_light_volume");
    light_builder_.reset(new CompiledModes{std::move(program), std::move(kernel), nullptr});
    light_builder_key_ = builder_key;
  }
  const size_t cells = size_t(g.dims.s[0]) * size_t(g.dims.s[1]) * size_t(g.dims.s[2]);
  light_volume_ = cl::Buffer(ctx_, cells * sizeof(float), CL_MEM_READ_WRITE, "light volume");
  cl::Buffer params(ctx_, sizeof(p), CL_MEM_READ_ONLY, "render parameters");
  params.write(ctx_, &p, sizeof(p));
  cl::Kernel& k = light_builder_->kernel;
  k.set_arg(0, volume.volume_buffer());
  k.set_arg(1, params);
  k.set_arg(2, light_volume_);
  set_page_args(k, 3, volume);
  const size_t global[3] = {size_t(g.dims.s[0]), size_t(g.dims.s[1]), size_t(g.dims.s[2])};
  cl_event ev = nullptr;
  cl::launch_default(ctx_, k, 3, global, &ev);
  times_.light_volume_ms = cl::event_milliseconds(ev);
  light_volume_key_ = key;
  return light_volume_;
}

Image DeviceRenderer::render(const DeviceVolume& volume, const RenderSettings& settings, const Camera& camera) {
  gpu::RenderParams params = make_render_params(settings, camera, volume.desc());
  if (volume.storage() == Storage::bricks)
    set_brick_params(params, volume.brick_grid(), volume.brick_layout());
  const int W = camera.width, H = camera.height;
  const size_t pixels = size_t(W) * size_t(H);
  times_ = FrameTimes{};
  auto timed = cl::event_milliseconds;
  cl_event ev = nullptr;
  const std::vector<glm::vec4> lut = make_device_lut(settings);
  params.tf_zero_below = settings.classifier == Classifier::tf ? tf_zero_below(lut) : -std::numeric_limits<float>::infinity();

  // Empty-space skipping applies to compositing only (projections need every sample).
  const bool skipping = settings.empty_space_skipping && settings.blend == Blend::composite;
  const glm::ivec3 cells = volume.macrocell_grid();
  params.macro_dims = {{cells.x, cells.y, cells.z, skipping ? kMacrocellSize : 0}};
  // The leap codes depend on the volume, the classifier and its table only: rebuilt on the host
  // (a transform over every macrocell) only when one of them changes.
  const bool tf = settings.classifier == Classifier::tf;
  if (!leap_code_buffer_.get() || leap_codes_skipping_ != skipping || leap_codes_volume_ != volume.serial() ||
      leap_codes_tf_ != tf || (tf && leap_codes_lut_ != lut)) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<cl_uchar> codes =
        skipping ? macrocell_leap_codes(macrocell_occupancy(volume, settings, lut), cells) : std::vector<cl_uchar>(1, 0);
    times_.leap_codes_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    leap_code_buffer_ = cl::Buffer(ctx_, codes.size(), CL_MEM_READ_ONLY, "macrocell leap codes");
    leap_code_buffer_.write(ctx_, codes.data(), codes.size(), &ev);
    times_.upload_ms += timed(ev);
    leap_codes_skipping_ = skipping;
    leap_codes_volume_ = volume.serial();
    leap_codes_tf_ = tf;
    leap_codes_lut_ = tf ? lut : std::vector<glm::vec4>{};
  }
  const cl::Buffer& leap_code_buffer = leap_code_buffer_;

  // Reuses a per-frame buffer when it has the size asked for.
  auto sized = [this](cl::Buffer& buffer, size_t bytes, cl_mem_flags flags, const char* what) -> cl::Buffer& {
    if (!buffer.get() || buffer.bytes() != bytes) buffer = cl::Buffer(ctx_, bytes, flags, what);
    return buffer;
  };
  const cl::Buffer* light = nullptr;
  if (settings.shadows == Shadows::volume) {
    light = &light_volume(volume, params);
  } else {
    if (!dummy_light_buffer_.get()) {
      const float dummy_light = 1.0f;
      dummy_light_buffer_ = cl::Buffer(ctx_, sizeof(float), CL_MEM_READ_ONLY, "light volume");
      dummy_light_buffer_.write(ctx_, &dummy_light, sizeof(float));
    }
    light = &dummy_light_buffer_;
  }

  const cl::Buffer& params_buffer = sized(params_buffer_, sizeof(params), CL_MEM_READ_ONLY, "render parameters");
  params_buffer.write(ctx_, &params, sizeof(params), &ev);
  times_.upload_ms += timed(ev);
  const cl::Buffer& image_buffer = sized(image_buffer_, pixels * sizeof(cl_float4), CL_MEM_WRITE_ONLY, "image");
  const cl::Buffer& count_buffer = sized(count_buffer_, pixels * sizeof(cl_uint2), CL_MEM_WRITE_ONLY, "sample counts");
  const cl::Buffer& lut_buffer =
      sized(lut_buffer_, lut.size() * sizeof(cl_float4), CL_MEM_READ_ONLY, "transfer-function table");
  lut_buffer.write(ctx_, lut.data(), lut.size() * sizeof(cl_float4), &ev);
  times_.upload_ms += timed(ev);

  cl::Kernel& kernel = kernel_for(settings, camera, volume);
  kernel.set_arg(0, volume.volume_buffer());
  // On the fly or with bricks, the gradient argument is unused: any valid buffer will do.
  const bool dense_gradients = volume.gradient_storage() == GradientStorage::stored && volume.storage() == Storage::dense;
  kernel.set_arg(1, dense_gradients ? volume.gradient_density() : volume.volume_buffer());
  kernel.set_arg(2, lut_buffer);
  kernel.set_arg(3, leap_code_buffer);
  kernel.set_arg(4, *light);
  kernel.set_arg(5, params_buffer);
  kernel.set_arg(6, image_buffer);
  kernel.set_arg(7, count_buffer);
  cl_uint next_arg = 8;
  const cl::Buffer* depth_buffer = nullptr;
  if (settings.depth) {
    depth_buffer = &sized(depth_buffer_, pixels * sizeof(cl_float), CL_MEM_WRITE_ONLY, "depth");
    kernel.set_arg(next_arg++, *depth_buffer);
  }
  if (volume.density_fetch() == DensityFetch::image) kernel.set_arg(next_arg++, volume.density_image().get());
  set_page_args(kernel, next_arg, volume);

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
      kernel.launch(ctx_, 2, global, shape.data(), &ev, offset);
      times_.kernel_ms += timed(ev);
      ++times_.tiles;
      progress.update(times_.tiles);
    }

  Image img(W, H);
  image_buffer.read(ctx_, img.pixels.data(), pixels * sizeof(cl_float4), &ev);
  times_.readback_ms += timed(ev);
  if (depth_buffer) {
    img.depth.resize(pixels);
    depth_buffer->read(ctx_, img.depth.data(), pixels * sizeof(cl_float), &ev);
    times_.readback_ms += timed(ev);
  }
  counts_.resize(pixels);
  count_buffer.read(ctx_, counts_.data(), pixels * sizeof(cl_uint2), &ev);
  times_.readback_ms += timed(ev);
  for (const auto& c : counts_) {
    times_.primary_samples += c.s[0];
    times_.shadow_samples += c.s[1];
  }
  return img;
}

}  // namespace vr
