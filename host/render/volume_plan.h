// How a volume will live on a device, decided before anything is allocated: the storage (dense
// or bricks), the gradient layout (stored or on the fly) and the density fetch (buffer or 3-D
// image), with the byte counts `info` and `bench` report. A pure function of the request, the
// device's limits and the volume, so its rules are unit-tested without a device
// (tests/test_volume_plan.cpp); DeviceVolume carries the plan out.
#pragma once
#include <cstddef>
#include <optional>

#include "cl/runtime.h"
#include "render/bricks.h"
#include "scene/modes.h"
#include "volume/volume.h"

namespace vr {

// `automatic` resolved for a volume on a device: stored when the packed gradient buffer fits the
// device's largest allocation and density plus gradients take at most half its global memory.
// `other_bytes_per_voxel`: what else the volume keeps on the device (a density image: 4).
GradientStorage resolve_gradient_storage(GradientStorage requested, const cl::DeviceInfo& device, size_t voxels,
                                         size_t other_bytes_per_voxel = 0);

// `automatic` resolved: an image on GPU devices with 3-D image support whose limits the volume
// fits, the buffer elsewhere (the format itself is checked when the image is made).
DensityFetch resolve_density_fetch(DensityFetch requested, const cl::DeviceInfo& device, glm::ivec3 dims);

struct DeviceVolumeRequest {
  GradientStorage gradients = GradientStorage::automatic;
  DensityFetch fetch = DensityFetch::automatic;
  Storage storage = Storage::dense;
  size_t max_buffer_bytes = 0;  // the largest buffer to allocate (0: the device's largest allocation)
};

struct DeviceVolumePlan {
  Storage storage = Storage::dense;
  GradientStorage gradients = GradientStorage::stored;
  DensityFetch fetch = DensityFetch::buffer;
  // The image was not asked for by name (automatic): if the device refuses to make it, the
  // buffer serves instead of an error.
  bool image_falls_back = false;
  // Device bytes of the dense layout, and of bricks when they were weighed (0 otherwise).
  size_t dense_bytes = 0, planned_brick_bytes = 0;
  BrickLayout brick_layout;         // when bricks were weighed
  std::optional<BrickPlan> bricks;  // when bricks were weighed (the plan the atlas is built from)
};

// Throws DeviceLimitError for a volume the kernels cannot index (over 2^31-1 voxels) or bricks
// the device cannot hold (more atlas pages than the kernels take, more than its global memory),
// and InputError for bricks with an image fetch asked for.
DeviceVolumePlan plan_device_volume(const cl::DeviceInfo& device, const Volume& volume,
                                    const DeviceVolumeRequest& request);

}  // namespace vr
