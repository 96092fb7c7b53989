/* The compositing stage of the ray march (VR_BLEND_COMPOSITE): the ray's samples classified
 * (the report's classifier or a TF, shaded, with the light a shadow ray or the light volume
 * gives) and composited front to back with early termination, or back to front; empty space is
 * leapt over with the macrocell leap codes. Reads ray_sample.cl; called by render_image. */

/* Empty-space skipping. The host gives each macrocell the radius r of a cube of cells around it
 * that are all empty, or all occupied, like it (host/render/macrocells.h: code 1 + r for empty,
 * 128 + r for occupied), so a ray crosses that cube in one step: leaping over it when empty (the
 * "proximity clouds" idea), sampling it without further lookups when occupied. The step is a
 * slab test in cell coordinates u = u0 + m du, m counting samples along the walk from the first
 * one, so the cube's exit comes out in samples. */
typedef struct MacrocellWalk {
  float3 u0, du; /* cell coordinates of the first sample, and their change per sample */
  float3 inv_du; /* 1/du, 0 on axes the walk is parallel to */
  float3 ahead;  /* per axis: 1 where du > 0 (the upper face lies ahead), else 0 */
  float3 side;   /* per axis: +1 where du > 0, else -1: the direction a cube grows ahead */
  int3 parallel; /* per axis: -1 where du == 0 (no face bounds the walk), else 0 */
} MacrocellWalk;

inline MacrocellWalk macrocell_walk(__constant RenderParams* P, float3 first_sample, float3 sample_step) {
  MacrocellWalk w;
  const float3 cell_size = (float)max(P->macro_dims.w, 1) * P->volume.spacing.xyz;
  w.u0 = (first_sample - P->volume.origin.xyz) / cell_size;
  w.du = sample_step / cell_size;
  /* An axis with |du| so small that 1/du could overflow counts as parallel too (a ray that
   * crosses fewer than 1e-30 cells a sample never leaves its cell on that axis), so no
   * 0 * inf (NaN) reaches the minima. */
  w.parallel = fabs(w.du) < 1e-30f;
  const int3 up = w.du > 0.0f;
  w.inv_du = select(1.0f / w.du, (float3)(0.0f), w.parallel);
  w.ahead = select((float3)(0.0f), (float3)(1.0f), up);
  w.side = select((float3)(-1.0f), (float3)(1.0f), up);
  return w;
}

/* Where the walk leaves the cube around sample m's cell, in samples (those from m on before it
 * lie in the cube); *empty tells whether the cube is empty. */
inline float macrocell_leap(__global const uchar* leap_codes, __constant RenderParams* P, const MacrocellWalk* w, int m,
                            int* empty) {
  const int4 g = P->macro_dims;
  /* Truncation, not floor: see vol_cell. */
  const int3 c = clamp(convert_int3(w->u0 + (float)m * w->du), (int3)(0), g.xyz - 1);
  const int code = leap_codes[c.x + g.x * (c.y + g.y * c.z)];
  *empty = code < 128;
  const float r = (float)(code < 128 ? code - 1 : code - 128);
  /* The face ahead on each axis: c + 1 + r going up, c - r going down. */
  const float3 face = convert_float3(c) + w->ahead + w->side * r;
  const float3 m_face = select((face - w->u0) * w->inv_du, (float3)(INFINITY), w->parallel);
  /* Plain compares: no NaN arises here (see parallel), and fmin's NaN rules cost three
   * instructions each. */
  const float m_xy = m_face.x < m_face.y ? m_face.x : m_face.y;
  return m_xy < m_face.z ? m_xy : m_face.z;
}

/* Whether the walk's points m_a and m_b (in samples, fractional) lie in one macrocell and it is
 * empty: the ray's density between them then takes that cell's values only, of zero opacity
 * (rounding across a face errs by far less than the voxel of margin each cell's range has). */
inline int macrocell_empty_between(__global const uchar* leap_codes, __constant RenderParams* P,
                                   const MacrocellWalk* w, float m_a, float m_b) {
  const int4 g = P->macro_dims;
  const int3 a = clamp(convert_int3(w->u0 + m_a * w->du), (int3)(0), g.xyz - 1);
  const int3 b = clamp(convert_int3(w->u0 + m_b * w->du), (int3)(0), g.xyz - 1);
  if (any(a != b)) return 0;
  return leap_codes[a.x + g.x * (a.y + g.y * a.z)] < 128;
}

/* ceil(x) as an int for x in (-1, INT_MAX): conversion and a compare, where ceil itself is a
 * libm-style sequence on some devices. */
inline int ceil_to_int(float x) {
  const int i = (int)x;
  return (float)i < x ? i + 1 : i;
}

#if VR_MODE_PREINTEGRATE
/* Whether the segment between densities rho_a and rho_b can contribute: the cheap test every
 * segment takes first, inline (most fail it on a sharp TF). */
inline int segment_may_contribute(__constant RenderParams* P, float rho_a, float rho_b) {
  return fmax(rho_a, rho_b) >= P->tf_zero_below; /* else every density between: zero opacity */
}

/* --preintegrate: the premultiplied colour and opacity, unshaded, of the segment from the point
 * visited before (density rho_a) to the current one (rho_b), its front the end nearer the eye (a
 * going forward, b going backward): a whole step from the table; a partial one (the ray's ends,
 * ratio x dt with ratio < 1) integrated. The call sites know which they have, and PoCL inlines
 * the lookup only where no function around it holds the integration as well (it kept such a
 * function out of line: 30 instructions of calls a segment). */
inline float4 segment_whole(__global const float4* preint_table, float rho_a, float rho_b) {
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
  return preintegrated_lookup(preint_table, rho_a, rho_b);
#else
  return preintegrated_lookup(preint_table, rho_b, rho_a);
#endif
}

inline float4 segment_partial(__global const float4* lut, __constant RenderParams* P, float rho_a, float rho_b,
                              float ratio) {
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
  return preintegrated_partial(lut, P->tf_size, rho_a, rho_b, ratio);
#else
  return preintegrated_partial(lut, P->tf_size, rho_b, rho_a, ratio);
#endif
}

/* The classified segment seg (seg.w > 0) from t_a to t_b shaded as a sample at its midpoint,
 * with the gradient there: the point whose colour the segment carries (the ends' gradients would
 * light it as if it lay at either end; one fetch a segment, as one a sample after
 * post-classification). Gradient opacity scales the segment's opacity. Premultiplied. */
static inline float4 shade_segment(VolumeSource density, __global const float4* gradient_density,
                                   __global const float* light_volume, __constant RenderParams* P, float3 o, float3 d,
                                   float t_a, float t_b, float4 seg, uint* shadow_samples) {
  float a = seg.w;
  float3 rgb = seg.xyz / seg.w; /* straight, as the TF's colour of a sample */
  if (P->shading_flags & (VR_SHADE_LIGHTING | VR_SHADE_GRADIENT_OPACITY)) {
    const float3 p = o + (0.5f * (t_a + t_b)) * d;
    const float3 g = sample_gradient(density, gradient_density, P, p);
    if (P->shading_flags & VR_SHADE_GRADIENT_OPACITY) {
      const float g_max = P->volume.max_gradient_norm;
      a *= g_max > 0.0f ? fmin(fast_norm(g) / g_max, 1.0f) : 0.0f;
    }
    if (P->shading_flags & VR_SHADE_LIGHTING)
      rgb = shade_surface(P, p, d, rgb, g, light_transmittance(density, light_volume, P, p, shadow_samples));
  }
  return (float4)(rgb * a, a);
}
#endif

/* Samples are visited in compositing order by their rank m: forward k = m, backward
 * k = count-1-m, sample m at distance m dt from the first one. With skipping, the ray leaps
 * cell by cell (or empty cube by empty cube) in the same order, each step taking the samples
 * before its exit; those of empty cubes are jumped over. A sample that rounding places in a
 * neighbouring cell lies within far less than a voxel of it, and each cell's min/max covers
 * one voxel beyond its faces, so skipping stays conservative. Positions are always
 * t_start + (k + j) dt, so the image is the same with or without skipping.
 * With --preintegrate sample m stands for the segment that ends at it, from the sample before it
 * in visiting order (m = 0: from the ray's end in that direction, a partial segment), and one
 * more partial segment runs from the last sample to the ray's other end: the ray's whole length
 * in the clipped box is integrated. Segments between two samples of an empty cube are empty (the
 * ray's density between them takes values of the cube's cells only), so a leap still skips them,
 * but it takes the cube's first sample, whose segment enters the cube; after a leap the sample
 * before the next one is fetched again. So are those between samples of empty cubes the walk
 * crosses one after the other (the density along the ray is continuous, so every value between
 * two such samples is taken in one of the cubes): a leap straight after one takes no sample. */
static inline MarchResult march_composite(VolumeSource density, __global const float4* gradient_density,
                                          __global const float4* lut, __global const uchar* leap_codes,
                                          __global const float* light_volume, __constant RenderParams* P,
                                          const RaySpan* ray VR_IMAGE_PARAM VR_PREINT_PARAM) {
  const float3 o = ray->o, d = ray->d;
  const float t_start = ray->t_start, j = ray->j;
  const int count = ray->count, k_lo = ray->k_lo, k_hi = ray->k_hi;
  MarchResult r = march_nothing();
  float3 C = (float3)(0.0f);
  float A = 0.0f;
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
  const float t_first = t_start + j * P->dt;
  const float3 walk_dir = d;
  const int m_lo = k_lo, m_hi = k_hi;
#else
  const float t_first = t_start + ((float)(count - 1) + j) * P->dt;
  const float3 walk_dir = -d;
  const int m_lo = count - k_hi, m_hi = count - k_lo;
#endif
  const int skipping = P->macro_dims.w > 0 && count > 0;
  const MacrocellWalk walk = macrocell_walk(P, o + t_first * d, walk_dir * P->dt);
#if VR_MODE_BRICK
  const float3 u_origin = (o - P->whole_origin.xyz) * P->volume.inv_spacing.xyz, u_dir = d * P->volume.inv_spacing.xyz;
#else
  const float3 u_origin = (o - P->volume.origin.xyz) * P->volume.inv_spacing.xyz, u_dir = d * P->volume.inv_spacing.xyz;
#endif
  int m = m_lo, terminated = 0;
#if VR_MODE_PREINTEGRATE
  /* The sample visited before (its rank and density); -2: none. */
  int prev_m = -2;
  float rho_prev = 0.0f;
  int leap_to = 0;
  /* The ray's ends in the walk's samples: where it enters (in visiting order) and leaves. */
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
  const float m_entry = -j, m_exit = (ray->t_end - t_first) / P->dt;
#else
  const float m_entry = (t_first - ray->t_end) / P->dt, m_exit = (float)(count - 1) + j;
#endif
  /* The step before leapt over an empty cube; at the start: the entry point lies in sample 0's
   * macrocell, which is empty, so the entry segment is empty and the cube needs no sample. */
  int leapt = skipping && m_lo == 0 && macrocell_empty_between(leap_codes, P, &walk, m_entry, 0.0f);
#endif
  while (m < m_hi && !terminated) {
    int m_end = m_hi;
    if (skipping) {
      int empty;
      const float e = macrocell_leap(leap_codes, P, &walk, m, &empty);
      /* The samples before the exit; at least sample m itself, which lies in the first cell
       * (up to rounding), so every step makes progress. */
      m_end = e < (float)m_hi ? max(ceil_to_int(e), m + 1) : m_hi;
      if (empty) {
#if VR_MODE_PREINTEGRATE
        if (leapt) { /* an empty cube right after one: no sample (see above) */
          m = m_end;
          continue;
        }
        leapt = 1;
        leap_to = m_end; /* after sample m */
        m_end = m + 1;
#else
        m = m_end;
        continue;
#endif
      }
#if VR_MODE_PREINTEGRATE
      else
        leapt = 0;
#endif
    }
    for (; m < m_end; ++m) {
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
      const int k = m;
#else
      const int k = count - 1 - m;
#endif
      const float t = t_start + ((float)k + j) * P->dt;
#if VR_MODE_BRICK
      if (!brick_owns(P, o + t * d)) continue;
#endif
      ++r.primary_samples;
      /* Classify from density first: a sample that contributes nothing (zero density for the
       * report's classifier, zero opacity for a TF) never fetches its gradient. The cell comes
       * from the ray in voxel coordinates (one multiply-add); p is needed for shading only. */
#if VR_MODE_BRICK
      const VolCell cell = vol_cell_at(&P->volume, (u_origin + t * u_dir) - P->brick_lo.xyz); /* grid_coords */
#else
      const VolCell cell = vol_cell_at(&P->volume, u_origin + t * u_dir);
#endif
      const float rho = cell_density(VR_KERNEL_DENSITY, P, cell);
#if VR_MODE_PREINTEGRATE
      /* At the position the sample before was (or would have been) taken at, so that a density
       * fetched again after a leap is the one carried without skipping. */
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
      const float t_prev = m == 0 ? t_start : t_start + ((float)(k - 1) + j) * P->dt;
#else
      const float t_prev = m == 0 ? ray->t_end : t_start + ((float)(k + 1) + j) * P->dt;
#endif
      if (prev_m != m - 1) rho_prev = cell_density(VR_KERNEL_DENSITY, P, vol_cell_at(&P->volume, u_origin + t_prev * u_dir));
      const float rho_a = rho_prev;
      prev_m = m;
      rho_prev = rho;
      if (!segment_may_contribute(P, rho_a, rho)) continue;
      const float4 seg = m == 0 ? segment_partial(lut, P, rho_a, rho, fabs(t - t_prev) / P->dt)
                                : segment_whole(preint_table, rho_a, rho);
      if (!(seg.w > 0.0f)) continue;
      const float4 src = shade_segment(density, gradient_density, light_volume, P, o, d, t_prev, t, seg, &r.shadow_samples);
#elif VR_MODE_CLASSIFIER == VR_CLASSIFIER_TF
      if (rho < P->tf_zero_below) continue; /* zero opacity without the lookup */
      const float4 tf = tf_lookup(lut, P->tf_size, rho);
      if (!(tf.w > 0.0f)) continue;
      const float3 p = o + t * d;
      float a = tf.w;
      float3 rgb = tf.xyz;
      if (P->shading_flags & (VR_SHADE_LIGHTING | VR_SHADE_GRADIENT_OPACITY)) {
        const float3 g = cell_gradient(density, gradient_density, P, cell);
        if (P->shading_flags & VR_SHADE_GRADIENT_OPACITY) {
          const float g_max = P->volume.max_gradient_norm;
          a *= g_max > 0.0f ? fmin(fast_norm(g) / g_max, 1.0f) : 0.0f;
        }
        if (P->shading_flags & VR_SHADE_LIGHTING)
          rgb = shade_surface(P, p, d, rgb, g, light_transmittance(density, light_volume, P, p, &r.shadow_samples));
      }
      const float4 src = (float4)(rgb * a, a); /* premultiplied */
#else
      if (!(rho > 0.0f)) continue;
      const float3 p = o + t * d;
      const float4 src = classify_report(density, light_volume, lut, P, p, d, rho,
                                         cell_gradient(density, gradient_density, P, cell), &r.shadow_samples);
#endif
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
      C += (1.0f - A) * src.xyz;
      A += (1.0f - A) * src.w;
#if VR_MODE_DEPTH
      if (A >= P->depth_threshold && r.depth == INFINITY) r.depth = t;
#endif
      if (A >= P->early_termination) {
        terminated = 1;
        break;
      }
#else
      C = src.xyz + (1.0f - src.w) * C;
      A = src.w + (1.0f - src.w) * A;
#endif
    }
#if VR_MODE_PREINTEGRATE
    if (leap_to > m) m = leap_to;
    leap_to = 0;
#endif
  }
#if VR_MODE_PREINTEGRATE
  /* The partial segment from the last sample visited to the ray's end in that direction (none
   * where both lie in one empty macrocell). */
  if (!terminated && count > 0 &&
      !(skipping && macrocell_empty_between(leap_codes, P, &walk, (float)(m_hi - 1), m_exit))) {
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
    const float t_a = t_start + ((float)(count - 1) + j) * P->dt, t_b = ray->t_end;
#else
    const float t_a = t_start + j * P->dt, t_b = t_start;
#endif
    if (prev_m != m_hi - 1) rho_prev = cell_density(VR_KERNEL_DENSITY, P, vol_cell_at(&P->volume, u_origin + t_a * u_dir));
    const float rho_b = cell_density(VR_KERNEL_DENSITY, P, vol_cell_at(&P->volume, u_origin + t_b * u_dir));
    const float4 seg = segment_may_contribute(P, rho_prev, rho_b)
                           ? segment_partial(lut, P, rho_prev, rho_b, fabs(t_b - t_a) / P->dt)
                           : (float4)(0.0f);
    const float4 src = seg.w > 0.0f ? shade_segment(density, gradient_density, light_volume, P, o, d, t_a, t_b, seg,
                                                    &r.shadow_samples)
                                    : (float4)(0.0f);
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
    C += (1.0f - A) * src.xyz;
    A += (1.0f - A) * src.w;
#if VR_MODE_DEPTH
    if (A >= P->depth_threshold && r.depth == INFINITY) r.depth = t_b;
#endif
#else
    C = src.xyz + (1.0f - src.w) * C;
    A = src.w + (1.0f - src.w) * A;
#endif
  }
#endif
  r.C = C;
  r.A = A;
  return r;
}
