/* Ray-march kernel: one work-item per pixel sets up its ray through the (clipped) box, hands it
 * to the stage of the blend mode (march_composite.cl, march_projection.cl, march_isosurface.cl;
 * a participating medium's compositing: march_media.cl)
 * and writes what the stage returns.
 * Output per pixel: (premultiplied colour C, accumulated opacity A) and the samples taken; the
 * host composites C, A over the background. With VR_MODE_DEPTH, also a depth per pixel.
 * The program text puts ray_sample.cl and the four stages before this file (ray_sample.cl's
 * header gives the order). */

/* Per-pixel jitter in [0,1) from an integer hash of (pixel, frame): the same bits on every
 * device and in the reference. */
inline float jitter_offset(uint px, uint py, uint frame) {
  uint h = px * 0x8da6b343u ^ py * 0xd8163841u ^ frame * 0xcb1ab31fu;
  h ^= h >> 16;
  h *= 0x7feb352du;
  h ^= h >> 15;
  h *= 0x846ca68bu;
  h ^= h >> 16;
  return (float)(h >> 8) * (1.0f / 16777216.0f);
}


/* The primary ray through the centre of pixel (px, py). */
inline void primary_ray(__constant RenderParams* P, int px, int py, float3* o, float3* d) {
  const int W = P->camera.width, H = P->camera.height;
  const float x = (2.0f * ((float)px + 0.5f) / (float)W - 1.0f) * P->camera.aspect;
  const float y = 1.0f - 2.0f * ((float)py + 0.5f) / (float)H;
#if VR_MODE_PROJECTION == VR_PROJECTION_ORTHOGRAPHIC
  *o = P->camera.position.xyz + P->ortho_half_height * (x * P->camera.right.xyz + y * P->camera.up.xyz);
  *d = P->camera.forward.xyz;
#else
  *o = P->camera.position.xyz;
  *d = normalize(P->camera.forward.xyz + P->camera.tan_half_fov * (x * P->camera.right.xyz + y * P->camera.up.xyz));
#endif
}

/* The samples of the ray o + t d with jitter offset j, none where it misses the clipped box:
 * t_start + (j + k) dt while inside, k = 0 .. floor((t_far - t_start)/dt - j). */
inline RaySpan ray_span(__constant RenderParams* P, float3 o, float3 d, float j) {
  RaySpan ray;
  ray.o = o;
  ray.d = d;
  ray.j = j;
  ray.t_start = 0.0f;
  ray.t_end = 0.0f;
  ray.count = 0;
  float t_near, t_far;
  ray.hit = ray_box_intersect(o, d, P->clip_min.xyz, P->clip_max.xyz, &t_near, &t_far);
  if (ray.hit) {
    ray.t_start = fmax(t_near, 0.0f);
    ray.t_end = t_far;
    const float span = (t_far - ray.t_start) / P->dt - j;
    ray.count = span >= 0.0f ? (int)span + 1 : 0;
  }
  ray.k_lo = 0;
  ray.k_hi = ray.count;
#if VR_MODE_BRICK
  /* The samples k_lo .. k_hi-1 cover the owned box (cut by the clipped box) with two samples
   * of margin on each side, for rounding; brick_owns decides each one. */
  ray.k_lo = ray.count;
  const float3 bmin = fmax(P->own_min.xyz, P->clip_min.xyz), bmax = fmin(P->own_max.xyz, P->clip_max.xyz);
  float b_near, b_far;
  if (ray.hit && ray_box_intersect(o, d, bmin, bmax, &b_near, &b_far)) {
    ray.k_lo = (int)clamp(floor((b_near - ray.t_start) / P->dt - j) - 2.0f, 0.0f, (float)ray.count);
    ray.k_hi = (int)clamp(ceil((b_far - ray.t_start) / P->dt - j) + 2.0f, 0.0f, (float)ray.count);
  }
#endif
  return ray;
}

__kernel void render_image(__global const float* volume_buffer, __global const float4* gradient_density,
                           __global const float4* lut, __global const uchar* macro_leap_codes,
                           __global const float* light_volume, __constant RenderParams* P, __global float4* image,
                           __global uint2* sample_counts
#if VR_MODE_DEPTH
                           , __global float* depth_out
#endif
#if VR_MODE_PREINTEGRATE
                           , __global const float4* preint_table
#endif
#if VR_MEDIA_EMISSION
                           , __global const float* emission_values
#endif
#if VR_MEDIA_TINT
                           , __global const float4* albedo_tint
#endif
#if VR_MODE_DENSITY == VR_DENSITY_IMAGE
                           /* the same densities as `density`, which shadow rays and on-the-fly
                            * gradients still read */
                           , __read_only image3d_t density_image
#endif
                           VR_BRICK_PAGE_PARAMS) {
  VR_VOLUME_SOURCE(volume_buffer, density);
  const int px = (int)get_global_id(0), py = (int)get_global_id(1);
  const int W = P->camera.width, H = P->camera.height;
  if (px >= W || py >= H) return;

  float3 o, d;
  primary_ray(P, px, py, &o, &d);
#if VR_MODE_JITTER
  const float j = jitter_offset((uint)px, (uint)py, (uint)P->frame_index);
#else
  const float j = 0.0f;
#endif
  const RaySpan ray = ray_span(P, o, d, j);
  /* A ray that crosses the box takes its stage even without samples: a brick's projection then
   * writes its empty value for the ranks' reduction. */
  MarchResult r = march_nothing();
  if (ray.hit) {
#if VR_MODE_BLEND == VR_BLEND_COMPOSITE && VR_MODE_CLASSIFIER == VR_CLASSIFIER_MEDIA
    r = march_media(density, lut, macro_leap_codes, light_volume, P, &ray VR_IMAGE_ARG VR_MEDIA_ARG);
#elif VR_MODE_BLEND == VR_BLEND_COMPOSITE
    r = march_composite(density, gradient_density, lut, macro_leap_codes, light_volume, P, &ray VR_IMAGE_ARG VR_PREINT_ARG);
#elif VR_MODE_BLEND == VR_BLEND_ISOSURFACE
    r = march_isosurface(density, gradient_density, lut, light_volume, P, &ray VR_IMAGE_ARG);
#else
    r = march_projection(density, lut, P, &ray VR_IMAGE_ARG);
#endif
  }
  const size_t pixel = (size_t)py * (size_t)W + (size_t)px;
  image[pixel] = (float4)(r.C, r.A);
  sample_counts[pixel] = (uint2)(r.primary_samples, r.shadow_samples);
#if VR_MODE_DEPTH
  depth_out[pixel] = r.depth;
#endif
}

#if VR_MODE_BRICK && VR_MODE_BLEND != VR_BLEND_COMPOSITE && VR_MODE_BLEND != VR_BLEND_ISOSURFACE
/* Bricks: the projection's pixels from the values the ranks reduced, (v, n) in x, y of each
 * pixel (render_image's raw output combined), classified in place as render_image does alone. */
__kernel void classify_projection(__global const float4* lut, __constant RenderParams* P, __global float4* image) {
  const size_t i = get_global_id(0);
  if (i >= (size_t)P->camera.width * (size_t)P->camera.height) return;
  const float4 raw = image[i];
  image[i] = projection_rgba(lut, P, raw.x, (int)raw.y);
}
#endif
