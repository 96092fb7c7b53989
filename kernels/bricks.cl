/* Building the brick storage of VR_STORAGE_BRICKS (layout: common.cl) one slab at a time: the
 * host uploads the z-planes [z_first, z_first + planes) that the bricks of brick layer bz need
 * (their aprons and the stencils of their stored gradients: voxels bz*8-1 .. bz*8+9), so the
 * dense volume never lives on the device. Built with the VR_MODE_GRADIENTS of the layout. */

/* One work-item per voxel of every slot of the layer (global size brick_grid.xy * VR_BRICK_SLOT,
 * VR_BRICK_SLOT): writes the voxel into its brick's slot; slots[] holds each brick's atlas slot
 * (-1: a constant brick, not stored). Apron voxels beyond the volume get the nearest face voxel
 * (never read: stencils clamp in global coordinates). Stored gradients are vol_voxel_gradient's,
 * the same operations as compute_gradients (gradient.cl). */
__kernel void fill_brick_slab(__global const float* planes, __constant VolumeDesc* vol, const int z_first, const int bz,
                              __global const int* slots, const int4 brick_grid, const int atlas_offset,
                              __global float* bricks) {
  const int x = (int)get_global_id(0), y = (int)get_global_id(1), lz = (int)get_global_id(2);
  if (x >= brick_grid.x * VR_BRICK_SLOT || y >= brick_grid.y * VR_BRICK_SLOT || lz >= VR_BRICK_SLOT) return;
  const int bx = x / VR_BRICK_SLOT, by = y / VR_BRICK_SLOT, lx = x - bx * VR_BRICK_SLOT, ly = y - by * VR_BRICK_SLOT;
  const int slot = slots[bx + brick_grid.x * by];
  if (slot < 0) return;
  const int3 n = vol->dims.xyz;
  const int i = clamp(bx * VR_BRICK_SIZE + lx - VR_BRICK_APRON_LO, 0, n.x - 1);
  const int j = clamp(by * VR_BRICK_SIZE + ly - VR_BRICK_APRON_LO, 0, n.y - 1);
  const int k = clamp(bz * VR_BRICK_SIZE + lz - VR_BRICK_APRON_LO, 0, n.z - 1);
  const size_t self = (size_t)i + (size_t)n.x * ((size_t)j + (size_t)n.y * (size_t)(k - z_first));
  const size_t at = (size_t)atlas_offset +
                    ((size_t)slot * (VR_BRICK_SLOT * VR_BRICK_SLOT * VR_BRICK_SLOT) +
                     (size_t)(lx + VR_BRICK_SLOT * (ly + VR_BRICK_SLOT * lz))) * VR_BRICK_WORDS;
#if VR_MODE_GRADIENTS == VR_GRADIENTS_STORED
  vstore4((float4)(vol_voxel_gradient_planes(planes, vol, i, j, k, z_first), planes[self]), 0, bricks + at);
#else
  bricks[at] = planes[self];
#endif
}

/* One work-item per brick of the layer: the largest |gradient| over the voxels from the brick's
 * corner to one past it (every voxel lies in some brick's range), 0 for constant bricks (their
 * gradients are 0); the host takes the maximum, the dense reductions' value exactly. */
__kernel void brick_slab_norms(__global const float* planes, __constant VolumeDesc* vol, const int z_first, const int bz,
                               __global const int* slots, const int4 brick_grid, __global float* norms) {
  const int bx = (int)get_global_id(0), by = (int)get_global_id(1);
  if (bx >= brick_grid.x || by >= brick_grid.y) return;
  const int3 n = vol->dims.xyz;
  float m = 0.0f;
  if (slots[bx + brick_grid.x * by] >= 0) {
    const int x0 = bx * VR_BRICK_SIZE, y0 = by * VR_BRICK_SIZE, z0 = bz * VR_BRICK_SIZE;
    const int x1 = min(x0 + VR_BRICK_SIZE, n.x - 1), y1 = min(y0 + VR_BRICK_SIZE, n.y - 1),
              z1 = min(z0 + VR_BRICK_SIZE, n.z - 1);
    for (int k = z0; k <= z1; ++k)
      for (int j = y0; j <= y1; ++j)
        for (int i = x0; i <= x1; ++i) m = fmax(m, length(vol_voxel_gradient_planes(planes, vol, i, j, k, z_first)));
  }
  norms[bx + brick_grid.x * by] = m;
}
