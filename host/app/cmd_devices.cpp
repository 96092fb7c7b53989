// `volrender devices`: every OpenCL platform and device.
#include <cstdio>

#include "app/commands.h"
#include "cl/runtime.h"

namespace vr::app {

void add_devices_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("devices", "List OpenCL platforms and devices");
  cmd->callback([] {
    // Nothing to list is an error like anywhere else (exit 3), so `volrender devices` can gate a script.
    const auto devices = cl::list_devices_or_throw();
    int last_platform = -1;
    for (const auto& d : devices) {
      if (d.platform_index != last_platform) {
        std::printf("platform %d: %s (%s)\n", d.platform_index, d.platform_name.c_str(), d.platform_vendor.c_str());
        last_platform = d.platform_index;
      }
      std::printf("  device %d: %s\n", d.device_index, d.name.c_str());
      std::printf("    vendor: %s\n    type: %s\n    version: %s\n    driver: %s\n", d.vendor.c_str(),
                  d.type_name().c_str(), d.version.c_str(), d.driver_version.c_str());
      std::printf("    compute_units: %u\n    global_memory_mib: %.1f\n    max_allocation_mib: %.1f\n",
                  d.compute_units, double(d.global_mem) / 1048576.0, double(d.max_alloc) / 1048576.0);
      std::printf("    max_work_group_size: %zu\n", d.max_work_group_size);
      std::printf("    max_work_item_sizes: %zux%zux%zu\n", d.max_work_item[0], d.max_work_item[1], d.max_work_item[2]);
      std::printf("    local_memory_kib: %.1f\n", double(d.local_mem) / 1024.0);
      if (d.image_support)
        std::printf("    image3d_max: %zux%zux%zu\n", d.image3d_max[0], d.image3d_max[1], d.image3d_max[2]);
      else
        std::printf("    image3d_max: none (no image support)\n");
    }
  });
}

}  // namespace vr::app
