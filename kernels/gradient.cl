/* Gradient preprocessing (report section 2.1) and the maximum gradient norm.
 * compute_gradients: one work-item per voxel, 3-D range; writes (gx, gy, gz, density) packed per
 * voxel, the layout the ray marcher fetches (one 16-byte load per trilinear corner).
 * gradient_norm_max: per work-group maximum of |g|; the host takes the max of the partials. */

#ifndef NORM_GROUP_SIZE
#define NORM_GROUP_SIZE 64
#endif

/* Interior voxel whose central difference serves voxel i on an axis of n voxels. */
inline int grad_stencil_center(int i, int n) { return n >= 3 ? clamp(i, 1, n - 2) : i; }

__kernel void compute_gradients(__global const float* density, __constant VolumeDesc* vol,
                                __global float4* gradient_density) {
  const int i = (int)get_global_id(0), j = (int)get_global_id(1), k = (int)get_global_id(2);
  const int nx = vol->dims.x, ny = vol->dims.y, nz = vol->dims.z;
  if (i >= nx || j >= ny || k >= nz) return;

  const int ci = grad_stencil_center(i, nx), cj = grad_stencil_center(j, ny), ck = grad_stencil_center(k, nz);
  const size_t sy = (size_t)nx, sz = (size_t)nx * (size_t)ny;
  const size_t c = (size_t)ci + sy * (size_t)cj + sz * (size_t)ck;
  float4 g = (float4)(0.0f);
  /* Central difference divided by the world distance between the two neighbours. */
  if (nx >= 3) g.x = (density[c + 1] - density[c - 1]) / (2.0f * vol->spacing.x);
  if (ny >= 3) g.y = (density[c + sy] - density[c - sy]) / (2.0f * vol->spacing.y);
  if (nz >= 3) g.z = (density[c + sz] - density[c - sz]) / (2.0f * vol->spacing.z);
  const size_t self = (size_t)i + sy * (size_t)j + sz * (size_t)k;
  g.w = density[self];
  gradient_density[self] = g;
}

/* Each work-item scans a contiguous chunk (contiguous, not strided: on CPU devices a work-item
 * runs its whole loop before the next starts, so strided access would thrash), then the group
 * reduces in local memory. */
__kernel __attribute__((reqd_work_group_size(NORM_GROUP_SIZE, 1, 1)))
void gradient_norm_max(__global const float4* gradient_density, const uint count, const uint chunk,
                       __global float* partial_max) {
  __local float scratch[NORM_GROUP_SIZE];
  const uint gid = (uint)get_global_id(0), lid = (uint)get_local_id(0);
  const uint begin = gid * chunk;
  const uint end = min(begin + chunk, count);
  float m = 0.0f;
  for (uint idx = begin; idx < end; ++idx) m = fmax(m, length(gradient_density[idx].xyz));
  scratch[lid] = m;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint s = NORM_GROUP_SIZE / 2; s > 0; s >>= 1) {
    if (lid < s) scratch[lid] = fmax(scratch[lid], scratch[lid + s]);
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  if (lid == 0) partial_max[get_group_id(0)] = scratch[0];
}
