// The storage, gradient and fetch decisions of a device volume (volume_plan.h).
#include "render/volume_plan.h"

#include <algorithm>
#include <string>

#include "util/error.h"

namespace vr {

GradientStorage resolve_gradient_storage(GradientStorage requested, const cl::DeviceInfo& device, size_t voxels,
                                         size_t other_bytes_per_voxel) {
  if (requested != GradientStorage::automatic) return requested;
  const double packed = double(voxels) * 4.0 * sizeof(float);
  const double total = packed + double(voxels) * double(sizeof(float) + other_bytes_per_voxel);
  const bool fits = packed <= double(device.max_alloc) && total <= 0.5 * double(device.global_mem);
  return fits ? GradientStorage::stored : GradientStorage::on_the_fly;
}

DensityFetch resolve_density_fetch(DensityFetch requested, const cl::DeviceInfo& device, glm::ivec3 dims) {
  if (requested != DensityFetch::automatic) return requested;
  const bool fits = device.image_support && size_t(dims.x) <= device.image3d_max[0] &&
                    size_t(dims.y) <= device.image3d_max[1] && size_t(dims.z) <= device.image3d_max[2];
  // A device that also calls itself a CPU (Oclgrind says GPU|CPU|ACCELERATOR) counts as a CPU.
  const bool gpu = (device.type & CL_DEVICE_TYPE_GPU) && !(device.type & CL_DEVICE_TYPE_CPU);
  return gpu && fits ? DensityFetch::image : DensityFetch::buffer;
}

namespace {

// Bricks the device cannot hold, refused before any allocation.
void check_brick_limits(const cl::DeviceInfo& device, const BrickLayout& l) {
  if (l.pages > VR_BRICK_MAX_PAGES)
    throw cl::DeviceLimitError("brick storage of " + cl::format_mib(l.bytes()) + " needs " + std::to_string(l.pages) +
                               " atlas buffers of at most " +
                               cl::format_mib((l.slot_floats() * sizeof(float)) << l.page_shift) +
                               " (the largest allocation); the kernels take at most " +
                               std::to_string(VR_BRICK_MAX_PAGES) + " (" + device.name + ")");
  if (l.bytes() > device.global_mem)
    throw cl::DeviceLimitError("brick storage needs " + cl::format_mib(l.bytes()) + " but the device has " +
                               cl::format_mib(device.global_mem) + " of global memory (" + device.name + ")");
}

// Bricks weighed against the dense layout of `p` (storage other than dense, no image asked for).
void weigh_bricks(DeviceVolumePlan& p, const cl::DeviceInfo& device, const Volume& volume,
                  const DeviceVolumeRequest& r) {
  const size_t max_buffer = r.max_buffer_bytes > 0 ? std::min<size_t>(r.max_buffer_bytes, device.max_alloc)
                                                   : size_t(device.max_alloc);
  p.bricks = plan_bricks(volume);
  // Automatic gradients with bricks: stored when the layout that would be used with them fits
  // (bricks page, so only the total counts: half the global memory, as for dense).
  if (r.gradients == GradientStorage::automatic) {
    const BrickLayout l = brick_layout(*p.bricks, GradientStorage::stored, max_buffer);
    const size_t dense_stored = dense_device_bytes(volume.voxel_count(), GradientStorage::stored, p.fetch);
    const bool bricks_chosen = resolve_storage(r.storage, dense_stored, l.bytes(), r.fetch) == Storage::bricks;
    if (bricks_chosen && l.pages <= VR_BRICK_MAX_PAGES && double(l.bytes()) <= 0.5 * double(device.global_mem)) {
      p.gradients = GradientStorage::stored;
      p.dense_bytes = dense_stored;
    }
  }
  p.brick_layout = brick_layout(*p.bricks, p.gradients, max_buffer);
  p.planned_brick_bytes = p.brick_layout.bytes();
  if (resolve_storage(r.storage, p.dense_bytes, p.planned_brick_bytes, r.fetch) != Storage::bricks) return;
  // Chosen under an automatic fetch that gave the dense layout an image (a GPU), bricks read
  // the buffer.
  p.storage = Storage::bricks;
  p.fetch = DensityFetch::buffer;
  p.image_falls_back = false;
  check_brick_limits(device, p.brick_layout);
}

}  // namespace

DeviceVolumePlan plan_device_volume(const cl::DeviceInfo& device, const Volume& volume,
                                    const DeviceVolumeRequest& r) {
  DeviceVolumePlan p;
  const size_t count = volume.voxel_count();
  // Bricks asked for read the buffer unless an image is asked for too (refused below).
  p.fetch = r.storage == Storage::bricks && r.fetch == DensityFetch::automatic
                ? DensityFetch::buffer
                : resolve_density_fetch(r.fetch, device, volume.dims);
  p.image_falls_back = r.fetch == DensityFetch::automatic;
  p.gradients = resolve_gradient_storage(r.gradients, device, count, p.fetch == DensityFetch::image ? sizeof(float) : 0);
  // The kernels index voxels with 32-bit integers in places (reductions, the macrocell walk).
  if (count > size_t(0x7fffffff))
    throw cl::DeviceLimitError("volume of " + std::to_string(count) +
                               " voxels: the device path takes at most 2^31-1 voxels");
  p.dense_bytes = dense_device_bytes(count, p.gradients, p.fetch);
  if (r.storage == Storage::bricks && p.fetch == DensityFetch::image)
    throw InputError("--storage bricks and --density-fetch image exclude each other (bricks read densities from "
                     "their atlas buffer, not from a 3-D image)");
  // Bricks are weighed unless an image is asked for, or unless the volume has channels or a
  // colour and no storage is asked for: those live in dense storage only (device_volume.h).
  const bool channels = !volume.channels.empty() || !volume.color.empty();
  if (r.storage != Storage::dense && r.fetch != DensityFetch::image && !(channels && r.storage == Storage::automatic))
    weigh_bricks(p, device, volume, r);
  return p;
}

}  // namespace vr
