// This process's brick of a sort-last render (app/brick_scene.h).
#include "app/brick_scene.h"

#include <chrono>

#include "util/error.h"
#include "util/interrupt.h"
#include "volume/load.h"

namespace vr::app {

BrickScene prepare_bricks(const VolumeOptions& volume, const DeviceOptions& device, const RenderOptions& render,
                          RenderGroup& group) {
  if (volume.volume_file.empty())
    throw InputError("--distribute bricks reads a --volume file by region (not --procedural or the default scene)");
  if (device.reference()) throw InputError("--distribute bricks renders on the OpenCL backend only (not --backend reference)");
  BrickScene scene;
  scene.settings = render.resolve();
  RenderSettings& s = scene.settings;
  if (s.shadows != Shadows::none)
    throw InputError("--distribute bricks: shadows (--shadows rays|volume) are not implemented across bricks (the light "
                     "crosses other ranks' bricks): render without shadows or use --distribute frames");
  // A brick is a region read of the density only (docs/media.md).
  if (!volume.channel.empty() || (s.classifier == Classifier::media && !s.media.emission.empty()))
    throw InputError("--distribute bricks: channels are not carried by --distribute bricks (--channel, --emission): "
                     "use --distribute frames");
  LoadOptions o = volume.load_options();
  o.region = [&scene, &group](glm::ivec3 dims, glm::dvec3 spacing) {
    scene.bricks = kd_split(dims, spacing, group.size());
    return brick_read_region(scene.bricks, group.rank());
  };
  StoredGrid grid = load_stored_grid(volume.volume_file, o);
  group.inputs_checked();
  // The file's min..max over the regions (with their ghosts they cover the grid), as the window
  // (the same densities: min..max maps into [0,1], where the clamp changes nothing).
  if (!o.range && !grid.values_are_densities) {
    const auto [lo, hi] = stored_range(grid);
    const std::array<double, 2> r = group.reduce_range({lo, hi});
    if (r[1] > r[0]) o.range = r;
  }
  scene.brick = volume_from_grid(grid, o);
  grid = StoredGrid{};
  scene.whole.dims = scene.brick.brick_of->dims;
  scene.whole.spacing = scene.brick.spacing;
  scene.whole.origin = scene.brick.brick_of->origin;
  validate(s, scene.whole);
  scene.backend = make_device_backend(device);  // the reference was refused above
  scene.backend->renderer().set_progress_mode(ProgressMode::never);
  scene.backend->prepare(scene.brick, s);
  group.checkpoint();
  // Every voxel's gradient is exact in some brick (ghost width 2), so the maximum over the
  // bricks is the whole volume's.
  if (!(s.gradient_max > 0.0f)) s.gradient_max = group.reduce_max(scene.backend->max_gradient_norm());
  s.brick = brick_view(scene.bricks, group.rank(), scene.whole.origin, scene.whole.spacing);
  return scene;
}

Image render_brick_frame(BrickScene& scene, RenderGroup& group, double* layer_ms) {
  const RenderSettings& s = scene.settings;
  throw_if_interrupted();
  const Camera cam = make_camera(s.camera, scene.whole, s.width, s.height);
  const auto t0 = std::chrono::steady_clock::now();
  const Image layer = scene.backend->render(s, cam).rgba;
  if (layer_ms) *layer_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  group.checkpoint();
  Image img = group.combine(layer, scene.bricks, s, cam, scene.whole.origin, scene.whole.spacing);
  if (group.rank() == 0 && s.blend != Blend::composite && s.blend != Blend::isosurface)
    scene.backend->renderer().classify_projection(scene.backend->volume(), img, s, cam);
  return img;
}

}  // namespace vr::app
