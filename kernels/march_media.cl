/* The participating-medium stage of the ray march (VR_CLASSIFIER_MEDIA, composite blending;
 * docs/media.md): density absorbs and scatters light with an RGB extinction
 * sigma_t = rho (absorb + scatter), the light is scattered once towards the eye through a
 * Henyey-Greenstein phase, attenuated on its way in by the shadows' Beer-Lambert transmittance
 * with the same sigma_t, and a channel may emit. Each step is integrated exactly for a medium
 * constant over the step: transmittance exp(-sigma_t dt) and source (1 - exp(-sigma_t dt)) / sigma_t
 * per RGB channel, no opacity clamp. Reads ray_sample.cl and march_composite.cl's macrocell walk;
 * called by render_image. */

/* 1: a channel emits (RenderSettings::Media::emission): `emission_values` holds it on the
 * density's grid, `lut` the emission colours over t in [0, 1]. 1: an RGB colour tints the
 * scattering albedo: `albedo_tint` per voxel. Both need dense storage (the host refuses bricks). */
#if VR_MODE_CLASSIFIER == VR_CLASSIFIER_MEDIA && VR_MODE_BRICK
#error "sort-last bricks composite one opacity per pixel, not a medium's RGB transmittance (the host refuses it)"
#endif
#ifndef VR_MEDIA_EMISSION
#define VR_MEDIA_EMISSION 0
#endif
#ifndef VR_MEDIA_TINT
#define VR_MEDIA_TINT 0
#endif
#if VR_MEDIA_EMISSION && VR_MEDIA_TINT
#define VR_MEDIA_PARAM , __global const float *emission_values, __global const float4 *albedo_tint
#define VR_MEDIA_ARG , emission_values, albedo_tint
#elif VR_MEDIA_EMISSION
#define VR_MEDIA_PARAM , __global const float *emission_values
#define VR_MEDIA_ARG , emission_values
#elif VR_MEDIA_TINT
#define VR_MEDIA_PARAM , __global const float4 *albedo_tint
#define VR_MEDIA_ARG , albedo_tint
#else
#define VR_MEDIA_PARAM
#define VR_MEDIA_ARG
#endif

/* 4 pi times the Henyey-Greenstein phase function at the cosine of the scattering angle: 1 for
 * g = 0, as in OpenVDB's VolumeRender (the in-scattered radiance of an isotropic medium lit by
 * light of radiance 1 is the light's). */
inline float hg_phase_4pi(float g, float cos_theta) {
  const float denom = 1.0f + g * g - 2.0f * g * cos_theta;
  return (1.0f - g * g) / (denom * sqrt(denom));
}

/* The light's RGB transmittance to p: exp(-sigma_t / rho * optical depth) per channel, the
 * optical depth (density x length) from a shadow ray or the light volume, which holds it under
 * media (VR_LIGHT_OPTICAL_DEPTH, kernels/macrocell.cl). */
inline float3 media_light(VolumeSource density, __global const float* light_volume, __constant RenderParams* P,
                          float3 p, uint* samples) {
#if VR_MODE_SHADOWS == VR_SHADOWS_RAYS
  return exp(-P->media_extinction.xyz * (P->shadow_dt * shadow_density_sum(density, P, p, samples)));
#elif VR_MODE_SHADOWS == VR_SHADOWS_VOLUME
  ++*samples;
  return exp(-P->media_extinction.xyz * vol_sample_trilinear(light_volume, &P->light_grid, p));
#else
  return (float3)(1.0f);
#endif
}

/* A channel on the density's grid (dense storage) at the sample's cell, by the scene's
 * interpolation. */
inline float channel_at(__global const float* values, __constant RenderParams* P, VolCell c) {
#if VR_MODE_INTERP == VR_INTERP_TRILINEAR
  return vol_interpolate(values, &P->volume, c);
#else
  return values[vol_cell_nearest(&P->volume, c)];
#endif
}

/* The emitted radiance per world unit at a sample: scale x t x colour(t). */
inline float3 media_emission(__global const float4* lut, __constant RenderParams* P, float value) {
  const float t = clamp((value - P->emission_lo) * P->emission_inv_width, 0.0f, 1.0f);
  return t > 0.0f ? (P->emission_scale * t) * tf_lookup(lut, P->tf_size, t).xyz : (float3)(0.0f);
}

/* What a step of length dt at sample p adds, seen through the transmittance before it: the
 * radiance its medium sends towards the eye, exactly integrated for constant coefficients. Its
 * own transmittance exp(-sigma_t dt) is returned in *step_T. */
static inline float3 media_step(VolumeSource density, __global const float* light_volume, __constant RenderParams* P,
                                float3 p, float3 d, float rho, float3 emitted, float3 tint, float3* step_T,
                                uint* shadow_samples) {
  const float3 sigma_t = rho * P->media_extinction.xyz;
  float3 source = emitted; /* radiance per world unit */
  const float3 sigma_s = rho * P->media_scatter.xyz * tint;
  if (any(sigma_s > 0.0f)) {
    /* The scattering angle's cosine: light travels along -L, scattered light along -d. */
    const float3 L = towards_light(P, p, d);
    const float phase = hg_phase_4pi(P->phase_g, dot(L, d));
    const float3 in_light = P->light_color.xyz * media_light(density, light_volume, P, p, shadow_samples) * phase;
    source += sigma_s * (in_light + P->ambient);
  }
  /* (1 - exp(-x)) / sigma_t through expm1, exact for small x; the step length where sigma_t = 0.
   * The transmittance from the same expm1 (one libm sequence a channel instead of two: 208 -> 174
   * instructions a scattering sample); its absolute error, an ulp of 1, is far below what the
   * early termination leaves. */
  const float3 x = sigma_t * P->dt;
  const float3 em1 = expm1(-x);
  *step_T = 1.0f + em1;
  const float3 weight = select(-em1 / sigma_t, (float3)(P->dt), sigma_t <= 0.0f);
  return source * weight;
}

/* Samples are visited as march_composite visits them (forward k = m, backward k = count-1-m),
 * with the same macrocell leaps over cubes whose medium neither attenuates nor emits (the host
 * decides them from density and the emission channel: host/render/leap_code_cache.cpp), so the
 * image is the same with or without skipping. Forward marching stops when the largest RGB
 * transmittance falls below 1 - early_termination. C is the radiance towards the eye, A one
 * minus the mean transmittance. */
static inline MarchResult march_media(VolumeSource density, __global const float4* lut,
                                      __global const uchar* leap_codes, __global const float* light_volume,
                                      __constant RenderParams* P, const RaySpan* ray VR_IMAGE_PARAM VR_MEDIA_PARAM) {
  const float3 o = ray->o, d = ray->d;
  const float t_start = ray->t_start, j = ray->j;
  const int count = ray->count, k_lo = ray->k_lo, k_hi = ray->k_hi;
  MarchResult r = march_nothing();
  float3 C = (float3)(0.0f), T = (float3)(1.0f);
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
  const float t_first = t_start + j * P->dt;
  const float3 walk_dir = d;
  const int m_lo = k_lo, m_hi = k_hi;
  const float T_stop = 1.0f - P->early_termination;
#else
  const float t_first = t_start + ((float)(count - 1) + j) * P->dt;
  const float3 walk_dir = -d;
  const int m_lo = count - k_hi, m_hi = count - k_lo;
#endif
  const int skipping = P->macro_dims.w > 0 && count > 0;
  const MacrocellWalk walk = macrocell_walk(P, o + t_first * d, walk_dir * P->dt);
  const float3 u_origin = (o - P->volume.origin.xyz) * P->volume.inv_spacing.xyz, u_dir = d * P->volume.inv_spacing.xyz;
  int m = m_lo, terminated = 0;
  while (m < m_hi && !terminated) {
    int m_end = m_hi;
    if (skipping) {
      int empty;
      const float e = macrocell_leap(leap_codes, P, &walk, m, &empty);
      m_end = e < (float)m_hi ? max(ceil_to_int(e), m + 1) : m_hi;
      if (empty) {
        m = m_end;
        continue;
      }
    }
    for (; m < m_end; ++m) {
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
      const int k = m;
#else
      const int k = count - 1 - m;
#endif
      const float t = t_start + ((float)k + j) * P->dt;
      ++r.primary_samples;
      const VolCell cell = vol_cell_at(&P->volume, u_origin + t * u_dir);
      /* A negative density would amplify: the medium takes none. */
      const float rho = fmax(cell_density(VR_KERNEL_DENSITY, P, cell), 0.0f);
#if VR_MEDIA_EMISSION
      const float3 emitted = media_emission(lut, P, channel_at(emission_values, P, cell));
#else
      const float3 emitted = (float3)(0.0f);
#endif
      if (!(rho > 0.0f) && !any(emitted > 0.0f)) continue;
#if VR_MEDIA_TINT
#if VR_MODE_INTERP == VR_INTERP_TRILINEAR
      const float3 tint = vol_interpolate4(albedo_tint, &P->volume, cell).xyz;
#else
      const float3 tint = albedo_tint[vol_cell_nearest(&P->volume, cell)].xyz;
#endif
#else
      const float3 tint = (float3)(1.0f);
#endif
      float3 step_T;
      const float3 added = media_step(density, light_volume, P, o + t * d, d, rho, emitted, tint, &step_T, &r.shadow_samples);
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
      C += T * added;
      T *= step_T;
#if VR_MODE_DEPTH
      if (1.0f - (T.x + T.y + T.z) / 3.0f >= P->depth_threshold && r.depth == INFINITY) r.depth = t;
#endif
      if (fmax(fmax(T.x, T.y), T.z) < T_stop) {
        terminated = 1;
        break;
      }
#else
      C = added + step_T * C;
      T *= step_T;
#endif
    }
  }
  r.C = C;
  r.A = 1.0f - (T.x + T.y + T.z) / 3.0f;
  return r;
}
