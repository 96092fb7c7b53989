/* Pre-integrated classification (VR_MODE_PREINTEGRATE, --preintegrate with the tf classifier and
 * compositing): a ray segment between two samples is classified from the table the host builds
 * over (front density, back density) (host/render/lut.h make_preintegration_table), so its
 * colour and opacity integrate the transfer function over every density between its ends.
 * A whole step (length dt) takes preintegrated_lookup, a partial one at an end of the ray
 * preintegrated_partial (march_composite.cl segment_whole, segment_partial). Reads ray_sample.cl;
 * march_composite.cl calls it. */

#ifndef VR_MODE_PREINTEGRATE
#define VR_MODE_PREINTEGRATE 0
#endif

/* The stages' parameter for the table, present in pre-integrated builds only. */
#if VR_MODE_PREINTEGRATE
#define VR_PREINT_PARAM , __global const float4 *preint_table
#define VR_PREINT_ARG , preint_table
#else
#define VR_PREINT_PARAM
#define VR_PREINT_ARG
#endif

/* A partial segment's sub-steps (preintegrated_partial): one per 1/64 of density it spans, at
 * most this many; a constant segment is one slab, exact. */
#ifndef VR_PREINT_PARTIAL_STEPS
#define VR_PREINT_PARTIAL_STEPS 16
#endif

/* Premultiplied colour and opacity of a whole step (length dt) from density s_front (its end
 * nearer the eye) to s_back: the table's entry interpolated bilinearly (densities clamped to
 * [0, 1], NaN -> 0, as tf_lookup does). */
inline float4 preintegrated_lookup(__global const float4* table, float s_front, float s_back) {
  const float last = (float)(VR_PREINT_SIZE - 1);
  const float x = (s_front >= 0.0f ? fmin(s_front, 1.0f) : 0.0f) * last;
  const float y = (s_back >= 0.0f ? fmin(s_back, 1.0f) : 0.0f) * last;
  const int i = min((int)x, VR_PREINT_SIZE - 2), k = min((int)y, VR_PREINT_SIZE - 2);
  __global const float4* e = table + k * VR_PREINT_SIZE + i;
  const float fx = x - (float)i;
  return lerp4(lerp4(e[0], e[1], fx), lerp4(e[VR_PREINT_SIZE], e[VR_PREINT_SIZE + 1], fx), y - (float)k);
}

/* A partial segment at an end of the ray (ratio < 1 of dt, at most two a ray), which the table
 * (segments of length dt) does not hold: integrated along its ramp in up to
 * VR_PREINT_PARTIAL_STEPS constant slabs from the 1-D table `lut` (opacity corrected for dt, so a
 * slab of length h takes 1 - (1 - a)^(h / dt)); most end segments span little density, and pow is
 * the cost here. */
static float4 preintegrated_partial(__global const float4* lut, int lut_size, float s_front, float s_back,
                                    float ratio) {
  if (!(ratio > 0.0f)) return (float4)(0.0f);
  const int steps = clamp((int)ceil(fabs(s_back - s_front) * 64.0f), 1, VR_PREINT_PARTIAL_STEPS);
  const float exponent = ratio / (float)steps;
  float3 C = (float3)(0.0f);
  float T = 1.0f;
  for (int s = 0; s < steps; ++s) {
    const float4 tf = tf_lookup(lut, lut_size, lerp(s_front, s_back, ((float)s + 0.5f) / (float)steps));
    const float a = tf.w > 0.0f ? 1.0f - exp2(exponent * log2(1.0f - fmin(tf.w, 1.0f))) : 0.0f;
    C += (T * a) * tf.xyz;
    T *= 1.0f - a;
  }
  return (float4)(C, 1.0f - T);
}
