// Tiled launch of render_image and the image readback.
#include "render/renderer.h"

#include <algorithm>
#include <cstdio>

#include "util/interrupt.h"

namespace vr {

DeviceRenderer::DeviceRenderer(const cl::Context& ctx)
    : ctx_(ctx), program_(ctx, {"shared_types.h", "common.cl", "raymarch.cl"}), kernel_(program_, "render_image") {}

Image DeviceRenderer::render(const DeviceVolume& volume, const RenderSettings& settings, const Camera& camera) {
  const gpu::RenderParams params = make_render_params(settings, camera, volume.desc());
  const int W = camera.width, H = camera.height;
  const size_t pixels = size_t(W) * size_t(H);
  cl::Buffer params_buffer(ctx_, sizeof(params), CL_MEM_READ_ONLY, "render parameters");
  params_buffer.write(ctx_, &params, sizeof(params));
  cl::Buffer image_buffer(ctx_, pixels * sizeof(cl_float4), CL_MEM_WRITE_ONLY, "image");

  kernel_.set_arg(0, volume.density());
  kernel_.set_arg(1, volume.gradient_density());
  kernel_.set_arg(2, params_buffer);
  kernel_.set_arg(3, image_buffer);

  times_ = FrameTimes{};
  const int tiles_x = (W + tile_ - 1) / tile_, tiles_y = (H + tile_ - 1) / tile_;
  const int total = tiles_x * tiles_y;
  const bool progress = progress_threshold_ > 0 && total > progress_threshold_;
  for (int ty = 0; ty < tiles_y; ++ty)
    for (int tx = 0; tx < tiles_x; ++tx) {
      throw_if_interrupted();
      // Global offsets place the tile; the kernel guards pixels beyond the image.
      const size_t offset[2] = {size_t(tx) * size_t(tile_), size_t(ty) * size_t(tile_)};
      const size_t global[2] = {size_t(std::min(tile_, W - tx * tile_)), size_t(std::min(tile_, H - ty * tile_))};
      cl_event ev = nullptr;
      kernel_.launch(ctx_, 2, global, local_.data(), &ev, offset);
      const cl::EventHandle event(ev);
      times_.kernel_ms += cl::event_milliseconds(event.get());
      ++times_.tiles;
      if (progress) std::fprintf(stderr, "\rrendering: %3d%%", 100 * times_.tiles / total);
    }
  if (progress) std::fprintf(stderr, "\n");

  Image img(W, H);
  cl_event ev = nullptr;
  image_buffer.read(ctx_, img.pixels.data(), pixels * sizeof(cl_float4), &ev);
  const cl::EventHandle event(ev);
  times_.readback_ms = cl::event_milliseconds(event.get());
  return img;
}

}  // namespace vr
