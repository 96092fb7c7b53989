/* Ray-march kernel of the report's renderer (sections 2.2-2.6): one work-item per pixel marches
 * its ray through the box at a fixed step, interpolates density and gradient, classifies with the
 * report's colormap + Phong transfer function, optionally attenuates the light by a shadow ray,
 * and composites forward (front to back) or backward (back to front).
 * Output per pixel: (premultiplied colour C, accumulated opacity A); the host composites it over
 * the background. */

/* The report's jet colormap of density (MATLAB-style piecewise-linear jet). */
inline float3 jet_colormap(float x) {
  x = clamp(x, 0.0f, 1.0f);
  return clamp((float3)(1.5f - fabs(4.0f * x - 3.0f), 1.5f - fabs(4.0f * x - 2.0f), 1.5f - fabs(4.0f * x - 1.0f)),
               0.0f, 1.0f);
}

/* Beer-Lambert transmittance from p towards the light: shadow samples at p + j*step*L,
 * j = 1, 2, ... while inside the box and before the light; T = prod exp(-kappa*rho_j*step),
 * evaluated as one exp of the summed optical depth. */
inline float shadow_transmittance(__global const float* density, __constant RenderParams* P, float3 p) {
  const float3 to_light = P->light_position.xyz - p;
  const float dist = length(to_light);
  if (dist <= 0.0f) return 1.0f;
  const float3 L = to_light / dist;
  float t_near, t_far;
  if (!ray_box_intersect(p, L, P->volume.box_min.xyz, P->volume.box_max.xyz, &t_near, &t_far)) return 1.0f;
  const float step = P->shadow_dt;
  const float t_end = fmin(t_far, dist);
  /* Integer trip count: sample j is inside iff j*step <= t_end. */
  const int count = (int)floor(t_end / step);
  float depth = 0.0f;
  for (int j = 1; j <= count; ++j) depth += vol_sample_trilinear(density, &P->volume, p + ((float)j * step) * L);
  return exp(-P->kappa * step * depth);
}

/* The report's classifier: colour and opacity of one sample. */
inline float4 classify_report(__global const float* density, __constant RenderParams* P, float3 p, float3 view_dir,
                              float rho, float3 g) {
  const float g_norm = length(g);
  const float g_max = P->volume.max_gradient_norm;
  /* Gradient-norm enhancement; a volume with g_max = 0 gets none (no 0/0). */
  const float boost = 1.0f + (g_max > 0.0f ? P->gradient_boost * g_norm / g_max : 0.0f);
  const float3 base = jet_colormap(rho);
  float3 phong = (float3)(P->ambient);
  if (g_norm > VR_MIN_GRADIENT_NORM) {
    const float3 N = g / g_norm;
    const float3 L = normalize(P->light_position.xyz - p);
    const float3 V = -view_dir;
    const float n_dot_l = dot(N, L);
    const float3 R = 2.0f * n_dot_l * N - L;
    const float diffuse = fmax(n_dot_l, 0.0f);
    const float specular = pow_int(fmax(dot(R, V), 0.0f), P->shininess);
    const float T = P->shadows == VR_SHADOWS_RAYS ? shadow_transmittance(density, P, p) : 1.0f;
    phong += T * P->light_color.xyz * (diffuse * base + (float3)(specular));
  }
  const float3 colour = P->gain * phong * (P->dt * rho * boost);
  const float transparency = exp(-rho * P->dt) * boost;
  return (float4)(colour, clamp(1.0f - transparency, 0.0f, 1.0f));
}

__kernel void render_image(__global const float* density, __global const float4* gradient_density,
                           __constant RenderParams* P, __global float4* image) {
  const int px = (int)get_global_id(0), py = (int)get_global_id(1);
  const int W = P->camera.width, H = P->camera.height;
  if (px >= W || py >= H) return;

  /* Primary ray through the pixel centre. */
  const float x = (2.0f * ((float)px + 0.5f) / (float)W - 1.0f) * P->camera.tan_half_fov * P->camera.aspect;
  const float y = (1.0f - 2.0f * ((float)py + 0.5f) / (float)H) * P->camera.tan_half_fov;
  const float3 o = P->camera.position.xyz;
  const float3 d = normalize(P->camera.forward.xyz + x * P->camera.right.xyz + y * P->camera.up.xyz);

  float3 C = (float3)(0.0f);
  float A = 0.0f;
  float t_near, t_far;
  if (ray_box_intersect(o, d, P->volume.box_min.xyz, P->volume.box_max.xyz, &t_near, &t_far)) {
    const float t_start = fmax(t_near, 0.0f);
    const int count = (int)floor((t_far - t_start) / P->dt) + 1;
    const int forward = P->composite == VR_COMPOSITE_FORWARD;
    for (int s = 0; s < count; ++s) {
      const int k = forward ? s : count - 1 - s;
      const float3 p = o + (t_start + (float)k * P->dt) * d;
      /* Density first: a sample with no density contributes nothing, so its gradient is never
       * fetched (the classifier's colour is proportional to density). */
      float rho;
      float3 g;
      if (P->interp == VR_INTERP_TRILINEAR) {
        rho = vol_sample_trilinear(density, &P->volume, p);
        if (!(rho > 0.0f)) continue;
        g = vol_sample_trilinear4(gradient_density, &P->volume, p).xyz;
      } else {
        const size_t idx = vol_nearest_index(&P->volume, p);
        rho = density[idx];
        if (!(rho > 0.0f)) continue;
        g = gradient_density[idx].xyz;
      }
      const float4 src = classify_report(density, P, p, d, rho, g);
      if (forward) {
        C += (1.0f - A) * src.xyz;
        A += (1.0f - A) * src.w;
        if (A >= P->early_termination) break;
      } else {
        C = src.xyz + (1.0f - src.w) * C;
        A = src.w + (1.0f - src.w) * A;
      }
    }
  }
  image[(size_t)py * (size_t)W + (size_t)px] = (float4)(C, A);
}
