/* The projection stage of the ray march (VR_BLEND_MIP, MINIP, AVERAGE): one value per ray over
 * all its samples (their maximum, minimum or sum), classified by projection_rgba; with
 * VR_MODE_BRICK the raw value and the sample count instead, for the ranks to reduce and
 * classify_projection to classify. Reads ray_sample.cl; called by render_image. */

static inline MarchResult march_projection(VolumeSource density, __global const float4* lut, __constant RenderParams* P,
                                           const RaySpan* ray VR_IMAGE_PARAM) {
  const float3 o = ray->o, d = ray->d;
  const float t_start = ray->t_start, j = ray->j;
  MarchResult r = march_nothing();
  float v = VR_MODE_BLEND == VR_BLEND_MINIP ? INFINITY : (VR_MODE_BLEND == VR_BLEND_MIP ? -INFINITY : 0.0f);
  int n = 0;
  for (int k = ray->k_lo; k < ray->k_hi; ++k) {
    const float t = t_start + ((float)k + j) * P->dt;
#if VR_MODE_BRICK
    if (!brick_owns(P, o + t * d)) continue;
#endif
    ++n;
    const float rho = sample_density(VR_KERNEL_DENSITY, P, o + t * d);
#if VR_MODE_DEPTH && VR_MODE_BLEND == VR_BLEND_MIP
    if (rho > v) { /* the first sample of the maximum */
      v = rho;
      r.depth = t;
    }
#elif VR_MODE_DEPTH && VR_MODE_BLEND == VR_BLEND_MINIP
    if (rho < v) {
      v = rho;
      r.depth = t;
    }
#elif VR_MODE_BLEND == VR_BLEND_MIP
    v = fmax(v, rho);
#elif VR_MODE_BLEND == VR_BLEND_MINIP
    v = fmin(v, rho);
#else
    v += rho;
#if VR_MODE_DEPTH
    if (rho > 0.0f && r.depth == INFINITY) r.depth = t; /* the first non-empty sample */
#endif
#endif
  }
  r.primary_samples = (uint)n;
#if VR_MODE_BRICK
  /* The raw value for the ranks' reduction (max, min or sum, and the sample count). */
  r.C = (float3)(v, (float)n, 0.0f);
#else
  const float4 c = projection_rgba(lut, P, v, n);
  r.C = c.xyz;
  r.A = c.w;
#endif
  return r;
}
