/* Gradient preprocessing (report section 2.1) and the maximum gradient norm.
 * compute_gradients: one work-item per voxel, 3-D range; writes (gx, gy, gz, density) packed per
 * voxel, the layout the ray marcher fetches (one 16-byte load per trilinear corner).
 * gradient_norm_max: per work-group maximum of |g|; the host takes the max of the partials.
 * gradient_norm_max_density: the same from the density alone, for volumes whose gradients are
 * computed on the fly (never stored).
 * The reductions take any work-group size the host chooses (host/cl/launch_shape.h), 1 included
 * and not only powers of two, with a __local scratch of one float per work-item sized at launch:
 * drivers limit kernels very differently (rusticl on llvmpipe: 32 for these). */

__kernel void compute_gradients(__global const float* density, __constant VolumeDesc* vol,
                                __global float4* gradient_density) {
  const int i = (int)get_global_id(0), j = (int)get_global_id(1), k = (int)get_global_id(2);
  const int nx = vol->dims.x, ny = vol->dims.y, nz = vol->dims.z;
  if (i >= nx || j >= ny || k >= nz) return;
  const size_t self = (size_t)i + (size_t)nx * ((size_t)j + (size_t)ny * (size_t)k);
  /* vol_voxel_gradient (common.cl): the central difference at the nearest interior voxel. */
  gradient_density[self] = (float4)(vol_voxel_gradient(density, vol, i, j, k), density[self]);
}

/* Work-group maximum of each work-item's m into partial_max[group] (local-memory tree). Each
 * round folds the upper ceil-half of the n live values onto the lower, so any n works; the
 * maximum is exact, so the result does not depend on the group size. */
inline void store_group_max(__local float* scratch, float m, __global float* partial_max) {
  const uint lid = (uint)get_local_id(0);
  scratch[lid] = m;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint n = (uint)get_local_size(0); n > 1;) {
    const uint lower = (n + 1) / 2; /* live values after this round */
    if (lid + lower < n) scratch[lid] = fmax(scratch[lid], scratch[lid + lower]);
    barrier(CLK_LOCAL_MEM_FENCE);
    n = lower;
  }
  if (lid == 0) partial_max[get_group_id(0)] = scratch[0];
}

/* Each work-item scans a contiguous chunk (contiguous, not strided: on CPU devices a work-item
 * runs its whole loop before the next starts, so strided access would thrash), then the group
 * reduces in local memory. */
__kernel void gradient_norm_max(__global const float4* gradient_density, const uint count, const uint chunk,
                                __global float* partial_max, __local float* scratch) {
  const uint begin = (uint)get_global_id(0) * chunk;
  const uint end = min(begin + chunk, count);
  float m = 0.0f;
  for (uint idx = begin; idx < end; ++idx) m = fmax(m, length(gradient_density[idx].xyz));
  store_group_max(scratch, m, partial_max);
}

__kernel void gradient_norm_max_density(__global const float* density, __constant VolumeDesc* vol, const uint count,
                                        const uint chunk, __global float* partial_max, __local float* scratch) {
  const uint begin = (uint)get_global_id(0) * chunk;
  const uint end = min(begin + chunk, count);
  const uint nx = (uint)vol->dims.x, ny = (uint)vol->dims.y;
  float m = 0.0f;
  for (uint idx = begin; idx < end; ++idx) {
    const uint i = idx % nx, j = (idx / nx) % ny, k = idx / (nx * ny);
    m = fmax(m, length(vol_voxel_gradient(density, vol, (int)i, (int)j, (int)k)));
  }
  store_group_max(scratch, m, partial_max);
}
