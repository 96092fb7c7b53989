// `volrender info`: what a volume is and its max gradient norm from the chosen backend; with no
// volume given, the default scene that render uses then.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "app/commands.h"
#include "app/options.h"
#include "render/device_backend.h"
#include "volume/vdb.h"

namespace vr::app {

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Describe a volume (default: the default scene): dims, spacing, range, max gradient norm");
  auto vol = std::make_shared<VolumeOptions>();
  auto dev = std::make_shared<DeviceOptions>();
  add_volume_options(*cmd, *vol);
  add_device_options(*cmd, *dev);
  auto storage = std::make_shared<std::string>("auto");
  cmd->add_option("--storage", *storage, "the device layout to report: dense, bricks or auto (as render chooses)")
      ->check(CLI::IsMember(mode_names<Storage>()))
      ->capture_default_str();
  cmd->callback([vol, dev, storage] {
    if (!vol->volume_file.empty() && is_vdb_path(vol->volume_file)) {
      // Every grid first: a file whose grids cannot be rendered still gets its listing.
      const VdbListing list = list_vdb_grids(vol->volume_file, vol->load_options());
      std::printf("grids: %zu\n", list.grids.size());
      for (size_t i = 0; i < list.grids.size(); ++i) {
        const VdbGridInfo& g = list.grids[i];
        char box[160] = "empty";
        if (!g.box_known) std::snprintf(box, sizeof box, "not read");
        if (!g.empty)
          std::snprintf(box, sizeof box, "%d,%d,%d..%d,%d,%d", g.box_min.x, g.box_min.y, g.box_min.z, g.box_max.x, g.box_max.y,
                        g.box_max.z);
        std::printf("grid %zu: name=%s type=%s%s class=\"%s\" active_voxels=%llu active_box=%s voxel_size=%.9g,%.9g,%.9g "
                    "transform=%s%s\n",
                    i, g.name.c_str(), g.type.c_str(), g.saved_as_half ? " (saved as half)" : "", g.grid_class.c_str(),
                    (unsigned long long)g.active_voxels, box, g.voxel_size.x, g.voxel_size.y, g.voxel_size.z,
                    g.transform.c_str(), g.name == list.chosen ? " (rendered)" : "");
      }
      std::printf("rendered_grid: %s\n", list.chosen.empty() ? ("none: " + list.not_chosen).c_str() : list.chosen.c_str());
      std::fflush(stdout);
    }
    VolumeOptions with_color = *vol;
    // A .vdb's colour grid, as --classifier media reads it (an .nvdb's is refused there, not here).
    with_color.read_color = lower_extension(vol->volume_file) == "vdb";
    const Volume v = with_color.load();
    const ChosenBackend chosen = choose_backend(*dev);
    Backend* const backend = chosen.backend.get();
    RenderSettings layout;
    layout.storage = parse_mode<Storage>(*storage);
    backend->prepare(v, layout);
    const float gmax = backend->max_gradient_norm();
    const std::string device = dev->reference() ? "host (scalar C++)" : backend->description();
    const auto& s = v.source;
    const glm::vec3 box = v.box_size();
    const glm::vec2 dr = value_range(v.density);
    std::printf("source: %s\nformat: %s\ndtype: %s\n", s.name.c_str(), s.format.c_str(), s.dtype.c_str());
    std::printf("dims: %d %d %d\n", v.dims.x, v.dims.y, v.dims.z);
    std::printf("spacing: %.9g %.9g %.9g\n", s.file_spacing.x, s.file_spacing.y, s.file_spacing.z);
    std::printf("origin: %.9g %.9g %.9g\n", s.file_origin.x, s.file_origin.y, s.file_origin.z);
    std::printf("world: %s\n", vol->world.c_str());
    std::printf("world_spacing: %.9g %.9g %.9g\n", v.spacing.x, v.spacing.y, v.spacing.z);
    std::printf("world_box: %.9g %.9g %.9g\n", box.x, box.y, box.z);
    std::printf("range: %.9g %.9g\n", s.raw_min, s.raw_max);
    std::printf("mapping: %s\n", s.mapping.c_str());
    std::printf("density_range: %.9g %.9g\n", dr.x, dr.y);
    // The channels' stored values (docs/media.md), each with its range and where it came from.
    std::printf("channels: %zu\n", v.channels.size());
    for (const Channel& c : v.channels)
      std::printf("channel %s: range %.9g %.9g, %s from %s, %s\n", c.name.c_str(), c.source.raw_min, c.source.raw_max,
                  c.source.dtype.c_str(), c.source.name.c_str(), c.source.mapping.c_str());
    if (!v.color.empty()) {
      glm::vec3 lo = v.color[0], hi = v.color[0];
      for (const glm::vec3& c : v.color) lo = glm::min(lo, c), hi = glm::max(hi, c);
      std::printf("color: range %.9g %.9g %.9g .. %.9g %.9g %.9g\n", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
    }
    std::printf("max_gradient_norm: %.9g\n", gmax);
    std::printf("backend: %s\ndevice: %s\n", dev->backend.c_str(), device.c_str());
    if (chosen.device) {
      const DeviceVolume& dv = chosen.device->volume();
      std::printf("storage: %s\ngradients: %s\ndevice_bytes: %zu\ndense_device_bytes: %zu\n", mode_name(dv.storage()),
                  mode_name(dv.gradient_storage()), dv.device_bytes(), dv.dense_bytes());
      if (dv.planned_brick_bytes() > 0) std::printf("brick_device_bytes: %zu\n", dv.planned_brick_bytes());
      if (dv.storage() == Storage::bricks)
        std::printf("bricks: %zu of %zu stored (%d^3 voxels each)\natlas_buffers: %zu\n", dv.occupied_bricks(),
                    dv.brick_count(), kBrickSize, std::max<size_t>(dv.brick_layout().pages, 1));
    }
  });
}

}  // namespace vr::app
