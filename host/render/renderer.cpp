// Tiled launch of render_image and the image readback.
#include "render/renderer.h"

#include <algorithm>
#include <cstdio>

#include "util/interrupt.h"

namespace vr {

DeviceRenderer::DeviceRenderer(const cl::Context& ctx) : ctx_(ctx) {}

cl::Kernel& DeviceRenderer::kernel_for(const RenderSettings& settings, const Camera& camera) {
  const auto defines = mode_defines(settings, camera);
  std::string key;
  for (const auto& [name, value] : defines) key += name + "=" + value + ";";
  auto& slot = programs_[key];
  if (!slot) {
    cl::Program program(ctx_, {"shared_types.h", "common.cl", "raymarch.cl"}, defines);
    cl::Kernel kernel(program, "render_image");
    slot.reset(new CompiledModes{std::move(program), std::move(kernel)});
  }
  return slot->kernel;
}

Image DeviceRenderer::render(const DeviceVolume& volume, const RenderSettings& settings, const Camera& camera) {
  const gpu::RenderParams params = make_render_params(settings, camera, volume.desc());
  const int W = camera.width, H = camera.height;
  const size_t pixels = size_t(W) * size_t(H);
  times_ = FrameTimes{};
  auto timed = [](cl_event ev) {
    const cl::EventHandle event(ev);
    return cl::event_milliseconds(event.get());
  };
  cl_event ev = nullptr;
  cl::Buffer params_buffer(ctx_, sizeof(params), CL_MEM_READ_ONLY, "render parameters");
  params_buffer.write(ctx_, &params, sizeof(params), &ev);
  times_.upload_ms += timed(ev);
  cl::Buffer image_buffer(ctx_, pixels * sizeof(cl_float4), CL_MEM_WRITE_ONLY, "image");
  cl::Buffer count_buffer(ctx_, pixels * sizeof(cl_uint2), CL_MEM_WRITE_ONLY, "sample counts");
  const std::vector<glm::vec4> lut = make_device_lut(settings);
  cl::Buffer lut_buffer(ctx_, lut.size() * sizeof(cl_float4), CL_MEM_READ_ONLY, "transfer-function table");
  lut_buffer.write(ctx_, lut.data(), lut.size() * sizeof(cl_float4), &ev);
  times_.upload_ms += timed(ev);

  cl::Kernel& kernel = kernel_for(settings, camera);
  kernel.set_arg(0, volume.density());
  kernel.set_arg(1, volume.gradient_density());
  kernel.set_arg(2, lut_buffer);
  kernel.set_arg(3, params_buffer);
  kernel.set_arg(4, image_buffer);
  kernel.set_arg(5, count_buffer);

  const int tiles_x = (W + tile_ - 1) / tile_, tiles_y = (H + tile_ - 1) / tile_;
  const int total = tiles_x * tiles_y;
  const bool progress = progress_threshold_ > 0 && total > progress_threshold_;
  for (int ty = 0; ty < tiles_y; ++ty)
    for (int tx = 0; tx < tiles_x; ++tx) {
      throw_if_interrupted();
      // Global offsets place the tile; the kernel guards pixels beyond the image.
      const size_t offset[2] = {size_t(tx) * size_t(tile_), size_t(ty) * size_t(tile_)};
      const size_t global[2] = {size_t(std::min(tile_, W - tx * tile_)), size_t(std::min(tile_, H - ty * tile_))};
      kernel.launch(ctx_, 2, global, local_.data(), &ev, offset);
      times_.kernel_ms += timed(ev);
      ++times_.tiles;
      if (progress) std::fprintf(stderr, "\rrendering: %3d%%", 100 * times_.tiles / total);
    }
  if (progress) std::fprintf(stderr, "\n");

  Image img(W, H);
  image_buffer.read(ctx_, img.pixels.data(), pixels * sizeof(cl_float4), &ev);
  times_.readback_ms += timed(ev);
  std::vector<cl_uint2> counts(pixels);
  count_buffer.read(ctx_, counts.data(), pixels * sizeof(cl_uint2), &ev);
  times_.readback_ms += timed(ev);
  for (const auto& c : counts) {
    times_.primary_samples += c.s[0];
    times_.shadow_samples += c.s[1];
  }
  return img;
}

}  // namespace vr
