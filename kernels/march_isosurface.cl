/* The isosurface stage of the ray march (VR_BLEND_ISOSURFACE): the first sample at or above the
 * iso value, the hit refined by bisection between it and the sample before and a secant step in
 * the last bracket, shaded with the TF's (or the colormap's) colour at the iso value. Reads
 * ray_sample.cl; called by render_image. */

/* With bricks the samples of the margin are read too (unowned): the one before the first owned
 * sample brackets a hit there, as in the undivided ray (ghost layers hold it). */
static inline MarchResult march_isosurface(VolumeSource density, __global const float4* gradient_density,
                                           __global const float4* lut, __global const float* light_volume,
                                           __constant RenderParams* P, const RaySpan* ray VR_IMAGE_PARAM) {
  const float3 o = ray->o, d = ray->d;
  const float t_start = ray->t_start, j = ray->j;
  MarchResult r = march_nothing();
  float prev_t = t_start, prev_rho = 0.0f;
  for (int k = ray->k_lo; k < ray->k_hi; ++k) {
    const float t = t_start + ((float)k + j) * P->dt;
    const float rho = sample_density(VR_KERNEL_DENSITY, P, o + t * d);
#if VR_MODE_BRICK
    const int owned = brick_owns(P, o + t * d);
    r.primary_samples += owned ? 1u : 0u;
#else
    const int owned = 1;
    ++r.primary_samples;
#endif
    if (owned && rho >= P->iso_value) {
      float t_hit = t;
      if (k > 0) {
        float lo = prev_t, hi = t, rho_lo = prev_rho, rho_hi = rho;
        for (int s = 0; s < VR_ISO_REFINE_STEPS; ++s) {
          const float mid = 0.5f * (lo + hi);
          const float rho_mid = sample_density(VR_KERNEL_DENSITY, P, o + mid * d);
          if (rho_mid >= P->iso_value) {
            hi = mid;
            rho_hi = rho_mid;
          } else {
            lo = mid;
            rho_lo = rho_mid;
          }
        }
        /* Linear interpolation inside the last bracket. */
        t_hit = rho_hi > rho_lo ? lo + (hi - lo) * (P->iso_value - rho_lo) / (rho_hi - rho_lo) : hi;
      }
      const float3 p = o + t_hit * d;
      const float4 base = classify_value(lut, P, P->iso_value);
      const float3 g = sample_gradient(density, gradient_density, P, p);
      r.C = shade_surface(P, p, d, base.xyz, g, light_transmittance(density, light_volume, P, p, &r.shadow_samples));
      r.A = 1.0f;
      r.depth = t_hit;
      return r;
    }
    prev_t = t;
    prev_rho = rho;
  }
  return r;
}
