/* Per-volume preprocessing for the fast paths:
 * build_macrocells: min and max density of every macrocell (empty-space skipping); the host
 * turns them into an occupancy flag per cell for the current classifier.
 * build_light_volume: Beer-Lambert transmittance towards the light at every light-grid voxel,
 * with the shadow rays' own integrator (VR_SHADOWS_VOLUME samples it instead of marching); with
 * VR_LIGHT_OPTICAL_DEPTH (media, whose extinction is RGB) the optical depth in density x length,
 * which the media stage turns into RGB transmittance per channel. */

__kernel void build_macrocells(__global const float* density, __constant VolumeDesc* vol, const int4 cells,
                               __global float2* min_max) {
  const int cx = (int)get_global_id(0), cy = (int)get_global_id(1), cz = (int)get_global_id(2);
  if (cx >= cells.x || cy >= cells.y || cz >= cells.z) return;
  const int B = cells.w;
  const int nx = vol->dims.x, ny = vol->dims.y, nz = vol->dims.z;
  /* One voxel beyond the cell's faces: the trilinear support of every point within a voxel of
   * the cell (the ray marcher's cell walk may place a sample that close past a face). */
  const int x0 = max(cx * B - 1, 0), y0 = max(cy * B - 1, 0), z0 = max(cz * B - 1, 0);
  const int x1 = min((cx + 1) * B + 1, nx - 1), y1 = min((cy + 1) * B + 1, ny - 1), z1 = min((cz + 1) * B + 1, nz - 1);
  float lo = INFINITY, hi = -INFINITY;
  for (int z = z0; z <= z1; ++z)
    for (int y = y0; y <= y1; ++y) {
      const size_t row = (size_t)nx * ((size_t)y + (size_t)ny * (size_t)z);
      for (int x = x0; x <= x1; ++x) {
        const float v = density[row + (size_t)x];
        lo = fmin(lo, v);
        hi = fmax(hi, v);
      }
    }
  min_max[(size_t)cx + (size_t)cells.x * ((size_t)cy + (size_t)cells.y * (size_t)cz)] = (float2)(lo, hi);
}

__kernel void build_light_volume(__global const float* volume_buffer, __constant RenderParams* P,
                                 __global float* transmittance VR_BRICK_PAGE_PARAMS) {
  VR_VOLUME_SOURCE(volume_buffer, density);
  const int i = (int)get_global_id(0), j = (int)get_global_id(1), k = (int)get_global_id(2);
  const int4 n = P->light_grid.dims;
  if (i >= n.x || j >= n.y || k >= n.z) return;
  const float3 p = P->light_grid.origin.xyz + (float3)((float)i, (float)j, (float)k) * P->light_grid.spacing.xyz;
  uint unused = 0;
  const size_t voxel = (size_t)i + (size_t)n.x * ((size_t)j + (size_t)n.y * (size_t)k);
#if VR_LIGHT_OPTICAL_DEPTH
  transmittance[voxel] = P->shadow_dt * shadow_density_sum(density, P, p, &unused);
#else
  transmittance[voxel] = shadow_transmittance(density, P, p, &unused);
#endif
}
