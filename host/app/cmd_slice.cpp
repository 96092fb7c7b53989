// `volrender slice`: the central z slice of density and of gradient magnitude, side by side.
// A quick look at a volume and at the gradient stage without the renderer.
#include <algorithm>
#include <memory>

#include "app/commands.h"
#include "app/options.h"
#include "image/image.h"

namespace vr::app {

void add_slice_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("slice", "Write the central slice of density and gradient magnitude as a PNG");
  auto vol = std::make_shared<VolumeOptions>();
  auto dev = std::make_shared<DeviceOptions>();
  auto out = std::make_shared<std::string>();
  add_volume_options(*cmd, *vol);
  add_device_options(*cmd, *dev);
  cmd->add_option("--out", *out, "output PNG")->required();
  cmd->callback([vol, dev, out] {
    const Volume v = vol->load();
    const auto backend = make_backend(*dev);
    RenderSettings layout;
    layout.gradients = GradientStorage::stored;  // the slice shows stored gradients
    layout.storage = Storage::dense;             // ... read back from the dense buffer
    backend->prepare(v, layout);
    const std::vector<glm::vec4> gd = backend->gradient_density();
    const float gmax = backend->max_gradient_norm();
    const glm::vec2 range = value_range(v.density);
    const float span = range.y > range.x ? range.y - range.x : 1.0f;
    const int w = v.dims.x, h = v.dims.y, k = v.dims.z / 2;
    std::vector<glm::vec3> rgb(size_t(2 * w) * size_t(h));
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const size_t idx = v.index(i, j, k);
        const float d = (v.density[idx] - range.x) / span;
        const glm::vec3 g(gd[idx]);
        const float gm = gmax > 0 ? glm::length(g) / gmax : 0.0f;
        const size_t row = size_t(h - 1 - j) * size_t(2 * w);  // y up in the image
        rgb[row + size_t(i)] = glm::vec3(d);
        rgb[row + size_t(w + i)] = glm::vec3(gm);
      }
    write_png_rgb(*out, 2 * w, h, rgb, 1.0f);
  });
}

}  // namespace vr::app
