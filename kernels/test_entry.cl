/* Test-only kernels, assembled after the ray-march program's files (host/render/raymarch_program.h;
 * default modes, or a scene's modes with dense storage and the buffer fetch):
 * - a layout probe that reports sizeof/offsetof of the shared structs as the device compiler
 *   sees them (tests/test_layout.cpp compares them with the host's);
 * - stage entries, one per stage of the ray march, each calling the kernels' own function on
 *   inputs chosen by the host, so tests/test_stages.cpp compares every stage with the
 *   reference's function on its own (scripts/mutants.sh relies on them);
 * - the three stages of the ray march, each on rays set up as render_image sets them up. */

/* A member's offset as the distance between two addresses in one object. The classic
 * &((type*)0)->member is arithmetic on a null pointer (undefined), and rusticl 22.3 gave every
 * offset one less that way (seen in tests/test_layout.cpp; its renders agree with the host). */
#define VR_PROBE_OFFSET(type, member) ((int)((__private char*)&probe_##type.member - (__private char*)&probe_##type))

__kernel void layout_probe(__global int* out) {
  if (get_global_id(0) != 0) return;
  VolumeDesc probe_VolumeDesc;
  CameraDesc probe_CameraDesc;
  RenderParams probe_RenderParams;
  out[0] = (int)sizeof(VolumeDesc);
  out[1] = VR_PROBE_OFFSET(VolumeDesc, origin);
  out[2] = VR_PROBE_OFFSET(VolumeDesc, box_max);
  out[3] = VR_PROBE_OFFSET(VolumeDesc, max_gradient_norm);
  out[4] = (int)sizeof(CameraDesc);
  out[5] = VR_PROBE_OFFSET(CameraDesc, tan_half_fov);
  out[6] = VR_PROBE_OFFSET(CameraDesc, height);
  out[7] = (int)sizeof(RenderParams);
  out[8] = VR_PROBE_OFFSET(RenderParams, camera);
  out[9] = VR_PROBE_OFFSET(RenderParams, light_position);
  out[10] = VR_PROBE_OFFSET(RenderParams, light_color);
  out[11] = VR_PROBE_OFFSET(RenderParams, dt);
  out[12] = VR_PROBE_OFFSET(RenderParams, shading_flags);
  out[13] = VR_PROBE_OFFSET(RenderParams, early_termination);
  out[14] = VR_PROBE_OFFSET(RenderParams, clip_max);
  out[15] = VR_PROBE_OFFSET(RenderParams, frame_index);
  out[16] = VR_PROBE_OFFSET(RenderParams, macro_dims);
  out[17] = VR_PROBE_OFFSET(RenderParams, light_grid);
  out[18] = VR_PROBE_OFFSET(RenderParams, light_direction);
  out[19] = VR_PROBE_OFFSET(RenderParams, media_scatter);
  out[20] = VR_PROBE_OFFSET(RenderParams, emission_inv_width);
}

/* Trilinear and nearest density, and the stored and on-the-fly gradient, at points[i]:
 * out[4i] = (trilinear, nearest, 0, 0), out[4i+1] = stored gradient interpolated,
 * out[4i+2] = on-the-fly gradient, out[4i+3] = nearest voxel's gradient (on the fly). */
__kernel void stage_sample(__global const float* density, __global const float4* gradient_density,
                           __constant RenderParams* P, __global const float4* points, __global float4* out) {
  const size_t i = get_global_id(0);
  const float3 p = points[i].xyz;
  const VolCell c = vol_cell(&P->volume, p);
  out[4 * i] = (float4)(vol_sample_trilinear(density, &P->volume, p), density[vol_nearest_index(&P->volume, p)], 0.0f, 0.0f);
  out[4 * i + 1] = (float4)(vol_interpolate4(gradient_density, &P->volume, c).xyz, 0.0f);
  out[4 * i + 2] = (float4)(vol_gradient_on_the_fly(density, &P->volume, c), 0.0f);
  out[4 * i + 3] = (float4)(vol_voxel_gradient(density, &P->volume, c.i0 + (c.di && c.f.x >= 0.5f ? 1 : 0),
                                               c.j0 + (c.dj && c.f.y >= 0.5f ? 1 : 0),
                                               c.k0 + (c.dk && c.f.z >= 0.5f ? 1 : 0)),
                            0.0f);
}

/* The transfer-function table's lookup at density x[i]. */
__kernel void stage_tf_lookup(__global const float4* lut, int size, __global const float* x, __global float4* out) {
  const size_t i = get_global_id(0);
  out[i] = tf_lookup(lut, size, x[i]);
}

/* Shadow-ray transmittance from points[i] towards P->light_position, and its sample count. */
__kernel void stage_shadow(__global const float* density, __constant RenderParams* P, __global const float4* points,
                           __global float2* out) {
  const size_t i = get_global_id(0);
  uint samples = 0;
  const float T = shadow_transmittance(density, P, points[i].xyz, &samples);
  out[i] = (float2)(T, (float)samples);
}

/* The report's classifier on in[3i] = position, in[3i+1] = view direction, in[3i+2] = (gradient,
 * density); no shadows (the default mode), so the light volume argument is unused. */
__kernel void stage_classify_report(__global const float* density, __global const float4* lut, __constant RenderParams* P,
                                    __global const float4* in, __global float4* out) {
  const size_t i = get_global_id(0);
  uint samples = 0;
  out[i] = classify_report(density, density, lut, P, in[3 * i].xyz, in[3 * i + 1].xyz, in[3 * i + 2].w,
                           in[3 * i + 2].xyz, &samples);
}

/* Ray-box intersection of ray i: in[4i] = origin, in[4i+1] = direction, in[4i+2] = box min,
 * in[4i+3] = box max; out = (hit, t_near, t_far, 0), the t values only where hit. */
__kernel void stage_ray_box(__global const float4* in, __global float4* out) {
  const size_t i = get_global_id(0);
  float t_near = 0.0f, t_far = 0.0f;
  const int hit = ray_box_intersect(in[4 * i].xyz, in[4 * i + 1].xyz, in[4 * i + 2].xyz, in[4 * i + 3].xyz, &t_near, &t_far);
  out[i] = hit ? (float4)(1.0f, t_near, t_far, 0.0f) : (float4)(0.0f);
}

/* The stages on ray i: rays[2i] = origin, rays[2i+1] = (unit direction, jitter offset), its
 * samples laid out by ray_span as in render_image. out[2i] = (C, A) and out[2i+1] = (depth,
 * primary samples, shadow samples, the ray's sample count); nothing where the ray misses the
 * clipped box. march_projection follows the program's VR_MODE_BLEND (mip, minip, average). */
#define VR_STAGE_RAY(i) ray_span(P, rays[2 * (i)].xyz, rays[2 * (i) + 1].xyz, rays[2 * (i) + 1].w)
inline void stage_write(__global float4* out, size_t i, const RaySpan* ray, MarchResult r) {
  out[2 * i] = (float4)(r.C, r.A);
  out[2 * i + 1] = (float4)(r.depth, (float)r.primary_samples, (float)r.shadow_samples, (float)ray->count);
}

__kernel void stage_march_composite(__global const float* density, __global const float4* gradient_density,
                                    __global const float4* lut, __global const uchar* leap_codes,
                                    __global const float* light_volume, __constant RenderParams* P,
                                    __global const float4* rays, __global float4* out VR_PREINT_PARAM) {
  const size_t i = get_global_id(0);
  const RaySpan ray = VR_STAGE_RAY(i);
  stage_write(out, i, &ray,
              ray.hit ? march_composite(density, gradient_density, lut, leap_codes, light_volume, P, &ray VR_PREINT_ARG)
                      : march_nothing());
}

__kernel void stage_march_projection(__global const float* density, __global const float4* lut,
                                     __constant RenderParams* P, __global const float4* rays, __global float4* out) {
  const size_t i = get_global_id(0);
  const RaySpan ray = VR_STAGE_RAY(i);
  stage_write(out, i, &ray, ray.hit ? march_projection(density, lut, P, &ray) : march_nothing());
}

__kernel void stage_march_isosurface(__global const float* density, __global const float4* gradient_density,
                                     __global const float4* lut, __global const float* light_volume,
                                     __constant RenderParams* P, __global const float4* rays, __global float4* out) {
  const size_t i = get_global_id(0);
  const RaySpan ray = VR_STAGE_RAY(i);
  stage_write(out, i, &ray,
              ray.hit ? march_isosurface(density, gradient_density, lut, light_volume, P, &ray) : march_nothing());
}

/* A segment's pre-integrated colour and opacity (preintegrate.cl): in[i] = (front density, back
 * density, length ratio, 0), the table and the 1-D table of `lut_size` entries. */
__kernel void stage_preint_segment(__global const float4* table, __global const float4* lut, int lut_size,
                                   __global const float4* in, __global float4* out) {
  const size_t i = get_global_id(0);
  /* whole steps (ratio 1) from the table, the ray's partial end segments integrated, as the march */
  out[i] = in[i].z == 1.0f ? preintegrated_lookup(table, in[i].x, in[i].y)
                           : preintegrated_partial(lut, lut_size, in[i].x, in[i].y, in[i].z);
}

/* 4 pi times the Henyey-Greenstein phase (march_media.cl) at (g, cos theta) = g_cos[i]. */
__kernel void stage_hg_phase(__global const float2* g_cos, __global float* out) {
  const size_t i = get_global_id(0);
  out[i] = hg_phase_4pi(g_cos[i].x, g_cos[i].y);
}
