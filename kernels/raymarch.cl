/* Ray-march kernel: one work-item per pixel marches its ray through the (clipped) box at a fixed
 * step, interpolates density and gradient, classifies each sample (the report's colormap + Phong
 * classifier, or a 1D transfer function with VTK-style shading), optionally attenuates the light
 * by a shadow ray, and composites forward or backward; or projects the ray (MIP, MinIP,
 * average) or finds its first isosurface hit.
 * Output per pixel: (premultiplied colour C, accumulated opacity A); the host composites it over
 * the background. With VR_MODE_DEPTH, also a depth per pixel.
 * Modes are compile-time switches (VR_MODE_*, set by the host), so the sample loop has no mode
 * branches; the defaults below let the file compile on its own. */

#ifndef VR_MODE_INTERP
#define VR_MODE_INTERP VR_INTERP_TRILINEAR
#endif
#ifndef VR_MODE_COMPOSITE
#define VR_MODE_COMPOSITE VR_COMPOSITE_FORWARD
#endif
#ifndef VR_MODE_SHADOWS
#define VR_MODE_SHADOWS VR_SHADOWS_NONE
#endif
#ifndef VR_MODE_CLASSIFIER
#define VR_MODE_CLASSIFIER VR_CLASSIFIER_REPORT
#endif
#ifndef VR_MODE_BLEND
#define VR_MODE_BLEND VR_BLEND_COMPOSITE
#endif
#ifndef VR_MODE_PROJECTION
#define VR_MODE_PROJECTION VR_PROJECTION_PERSPECTIVE
#endif
#ifndef VR_MODE_JITTER
#define VR_MODE_JITTER 0
#endif
#ifndef VR_MODE_DENSITY
#define VR_MODE_DENSITY VR_DENSITY_BUFFER
#endif
#ifndef VR_LIGHT_AT_EYE
#define VR_LIGHT_AT_EYE 0
#endif
#ifndef VR_MODE_GRADIENTS
#define VR_MODE_GRADIENTS VR_GRADIENTS_STORED
#endif
/* 1: also write each pixel's depth (the ray parameter t of the sample the blend mode picks,
 * +inf where none: README "Conventions") into `depth_out`. Compiled in only when asked for. */
#ifndef VR_MODE_DEPTH
#define VR_MODE_DEPTH 0
#endif
/* 1: sort-last bricks (volrender-mpi --distribute bricks). The ray is the whole volume's (t_start
 * from the whole clipped box), and of its samples t_start + (k + j) dt only those inside
 * RenderParams.own_min/own_max are taken. Projections then write their raw value instead of a
 * colour (see projection_rgba), for the ranks to reduce and rank 0 to classify. One process
 * compiles without it, so its code is unchanged. */
#ifndef VR_MODE_BRICK
#define VR_MODE_BRICK 0
#endif

/* The Phong exponents are compiled in (the host passes them as defines), so x^n unrolls into
 * a few multiplications instead of a data-dependent loop. */
#ifndef VR_SHININESS
#define VR_SHININESS 32
#endif
#ifndef VR_SPECULAR_POWER
#define VR_SPECULAR_POWER 10
#endif

/* Norm without the overflow guards of length(): gradients of a volume are far from the float
 * range's ends, and this runs per sample. */
inline float fast_norm(float3 v) { return sqrt(dot(v, v)); }

/* The report's jet colormap of density (MATLAB-style piecewise-linear jet). */
inline float3 jet_colormap(float x) {
  x = clamp(x, 0.0f, 1.0f);
  return clamp((float3)(1.5f - fabs(4.0f * x - 3.0f), 1.5f - fabs(4.0f * x - 2.0f), 1.5f - fabs(4.0f * x - 1.0f)),
               0.0f, 1.0f);
}

/* Transfer-function lookup (rule in host/render/transfer_function.h): clamp, NaN -> 0, linear
 * interpolation between entries i/(size-1). */
inline float4 tf_lookup(__global const float4* lut, int size, float density) {
  float x = density >= 0.0f ? fmin(density, 1.0f) : 0.0f;
  const float t = x * (float)(size - 1);
  const int i = min((int)t, size - 2);
  return lerp4(lut[i], lut[i + 1], t - (float)i);
}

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

#if VR_MODE_DENSITY == VR_DENSITY_IMAGE
/* Texel i holds voxel i, its centre at i + 0.5 in unnormalised coordinates; clamping to the
 * edge texels matches the buffer path's clamp of positions to the box. Nearest reads the buffer
 * path's nearest voxel at integer coordinates (floor(u + 0.5) may round differently). */
#if VR_MODE_INTERP == VR_INTERP_TRILINEAR
__constant sampler_t vr_density_sampler = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_LINEAR;
#else
__constant sampler_t vr_density_sampler = CLK_NORMALIZED_COORDS_FALSE | CLK_ADDRESS_CLAMP_TO_EDGE | CLK_FILTER_NEAREST;
#endif
#define VR_DENSITY_SOURCE __read_only image3d_t density_image
#define VR_DENSITY_ARG density_image
#define VR_KERNEL_DENSITY density_image /* render_image's argument */
#else
#define VR_DENSITY_SOURCE VolumeSource density_values
#define VR_DENSITY_ARG density_values
#define VR_KERNEL_DENSITY density
#endif

/* Density of one sample from its cell (the ray marcher finds the cell once per sample for both
 * the density and the gradient). The image path rebuilds the clamped voxel coordinate c + f. */
inline float cell_density(VR_DENSITY_SOURCE, __constant RenderParams* P, VolCell c) {
#if VR_MODE_STORAGE == VR_STORAGE_BRICKS && VR_MODE_DENSITY == VR_DENSITY_IMAGE
#error "brick storage reads densities from the brick buffer, not an image (the host refuses the combination)"
#elif VR_MODE_STORAGE == VR_STORAGE_BRICKS && VR_MODE_INTERP == VR_INTERP_TRILINEAR
  return brick_interpolate(density_values, P, c); /* density_values: the brick buffer */
#elif VR_MODE_STORAGE == VR_STORAGE_BRICKS
  return brick_nearest(density_values, P, c);
#elif VR_MODE_DENSITY == VR_DENSITY_IMAGE && VR_MODE_INTERP == VR_INTERP_TRILINEAR
  const float3 u = (float3)((float)c.i0, (float)c.j0, (float)c.k0) + c.f + 0.5f;
  return read_imagef(density_image, vr_density_sampler, (float4)(u, 0.0f)).x;
#elif VR_MODE_DENSITY == VR_DENSITY_IMAGE
  const int4 i = (int4)(c.i0 + (c.di && c.f.x >= 0.5f ? 1 : 0), c.j0 + (c.dj && c.f.y >= 0.5f ? 1 : 0),
                        c.k0 + (c.dk && c.f.z >= 0.5f ? 1 : 0), 0);
  return read_imagef(density_image, vr_density_sampler, i).x;
#elif VR_MODE_INTERP == VR_INTERP_TRILINEAR
  return vol_interpolate(density_values, &P->volume, c);
#else
  return density_values[vol_cell_nearest(&P->volume, c)];
#endif
}

/* Voxel coordinates of world point p in the volume's grid. With bricks: those in the whole grid
 * less the brick's first voxel, an exact subtraction (both are multiples of the coordinate's
 * ulp), so a brick's samples equal the whole volume's bit for bit. Alone: vol_cell's. Two
 * statements: one expression could contract into fma(p - o, 1/s, -lo), rounded once. */
inline float3 grid_coords(__constant RenderParams* P, float3 p) {
#if VR_MODE_BRICK
  const float3 u = (p - P->whole_origin.xyz) * P->volume.inv_spacing.xyz;
  return u - P->brick_lo.xyz;
#else
  return (p - P->volume.origin.xyz) * P->volume.inv_spacing.xyz;
#endif
}

inline float sample_density(VR_DENSITY_SOURCE, __constant RenderParams* P, float3 p) {
  return cell_density(VR_DENSITY_ARG, P, vol_cell_at(&P->volume, grid_coords(P, p)));
}

/* The gradient at a sample: interpolated from the stored per-voxel gradients, or computed from
 * the density (VR_GRADIENTS_ON_THE_FLY; `gradient_density` is then unused). Nearest takes the
 * nearest voxel's gradient either way. With bricks both come from the brick buffer `density`
 * (`gradient_density` unused). */
inline float3 cell_gradient(VolumeSource density, __global const float4* gradient_density,
                            __constant RenderParams* P, VolCell c) {
#if VR_MODE_STORAGE == VR_STORAGE_BRICKS && VR_MODE_GRADIENTS == VR_GRADIENTS_ON_THE_FLY
#if VR_MODE_INTERP == VR_INTERP_TRILINEAR
  return brick_gradient_on_the_fly(density, P, c); /* density: the brick buffer */
#else
  return brick_nearest_gradient(density, P, c);
#endif
#elif VR_MODE_STORAGE == VR_STORAGE_BRICKS && VR_MODE_INTERP == VR_INTERP_TRILINEAR
  return brick_interpolate4(density, P, c).xyz;
#elif VR_MODE_STORAGE == VR_STORAGE_BRICKS
  return brick_nearest4(density, P, c).xyz;
#elif VR_MODE_GRADIENTS == VR_GRADIENTS_ON_THE_FLY
#if VR_MODE_INTERP == VR_INTERP_TRILINEAR
  return vol_gradient_on_the_fly(density, &P->volume, c);
#else
  return vol_voxel_gradient(density, &P->volume, c.i0 + (c.di && c.f.x >= 0.5f ? 1 : 0),
                            c.j0 + (c.dj && c.f.y >= 0.5f ? 1 : 0), c.k0 + (c.dk && c.f.z >= 0.5f ? 1 : 0));
#endif
#elif VR_MODE_INTERP == VR_INTERP_TRILINEAR
  return vol_interpolate4(gradient_density, &P->volume, c).xyz;
#else
  return gradient_density[vol_cell_nearest(&P->volume, c)].xyz;
#endif
}

inline float3 sample_gradient(VolumeSource density, __global const float4* gradient_density,
                              __constant RenderParams* P, float3 p) {
  return cell_gradient(density, gradient_density, P, vol_cell_at(&P->volume, grid_coords(P, p)));
}

/* The light reaching p: a shadow ray, a lookup in the precomputed light volume, or 1.
 * `samples` counts shadow samples for `volrender bench` (counted, not estimated). */
inline float light_transmittance(VolumeSource density, __global const float* light_volume,
                                 __constant RenderParams* P, float3 p, uint* samples) {
#if VR_MODE_SHADOWS == VR_SHADOWS_RAYS
  return shadow_transmittance(density, P, p, samples);
#elif VR_MODE_SHADOWS == VR_SHADOWS_VOLUME
  ++*samples;
  return vol_sample_trilinear(light_volume, &P->light_grid, p);
#else
  return 1.0f;
#endif
}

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

/* ceil(x) as an int for x in (-1, INT_MAX): conversion and a compare, where ceil itself is a
 * libm-style sequence on some devices. */
inline int ceil_to_int(float x) {
  const int i = (int)x;
  return (float)i < x ? i + 1 : i;
}

/* exp(-rho dt) of the report's classifier: from the per-dt table in lut[].x over rho in [0,1]
 * (linear interpolation, error below 1e-10 at dt = 0.005), exp() beyond it. No libm call in the
 * sample loop for densities in [0,1]. */
inline float report_extinction(__global const float4* lut, __constant RenderParams* P, float rho) {
  if (rho > 1.0f) return exp(-rho * P->dt);
  const float t = rho * (float)(P->tf_size - 1);
  const int i = min((int)t, P->tf_size - 2);
  return lerp(lut[i].x, lut[i + 1].x, t - (float)i);
}

/* The cosines of Phong shading for unit normal N at p: N.L and R.V, with L the unit vector
 * towards the light (-view_dir for a sample at the light), V = -view_dir and
 * R = 2 (N.L) N - L. With the light at the eye (VR_LIGHT_AT_EYE: a headlight with a perspective
 * camera) p lies on a ray from the light, so L = V and R.V = 2 (N.V)^2 - 1: no normalisation
 * per sample. */
inline float2 phong_cosines(__constant RenderParams* P, float3 p, float3 view_dir, float3 N) {
#if VR_LIGHT_AT_EYE
  const float n_dot_l = -dot(N, view_dir);
  return (float2)(n_dot_l, 2.0f * n_dot_l * n_dot_l - 1.0f);
#else
  /* A sample at the light itself is lit along the view ray (no 0/0). */
  const float3 to_light = P->light_position.xyz - p;
  const float length2 = dot(to_light, to_light);
  const float3 L = length2 > 0.0f ? to_light * rsqrt(length2) : -view_dir;
  const float n_dot_l = dot(N, L);
  return (float2)(n_dot_l, dot(2.0f * n_dot_l * N - L, -view_dir));
#endif
}

/* The report's classifier (section 2.3): colour (not premultiplied) and opacity of one sample.
 * static, so that its one call site inlines it (PoCL kept an external function as a call). */
static inline float4 classify_report(VolumeSource density, __global const float* light_volume,
                                     __global const float4* lut, __constant RenderParams* P, float3 p,
                                     float3 view_dir, float rho, float3 g, uint* shadow_samples) {
  const float g_norm = fast_norm(g);
  const float g_max = P->volume.max_gradient_norm;
  /* Gradient-norm enhancement; a volume with g_max = 0 gets none (no 0/0). */
  const float boost = 1.0f + (g_max > 0.0f ? P->gradient_boost * g_norm / g_max : 0.0f);
  const float3 base = jet_colormap(rho);
  /* Phong's ambient term lights the material's colour (the colormap's), like the diffuse term. */
  float3 phong = P->ambient * base;
  if (g_norm > VR_MIN_GRADIENT_NORM) {
    const float3 N = g / g_norm; /* the report's normal: the gradient itself */
    const float2 nl_rv = phong_cosines(P, p, view_dir, N);
    const float diffuse = fmax(nl_rv.x, 0.0f);
    /* No highlight where the light is behind the surface (N.L <= 0), as in shade_surface. */
    const float specular = nl_rv.x > 0.0f ? pow_int(fmax(nl_rv.y, 0.0f), VR_SHININESS) : 0.0f;
    const float T = light_transmittance(density, light_volume, P, p, shadow_samples);
    phong += T * P->light_color.xyz * (diffuse * base + (float3)(specular));
  }
  const float3 colour = P->gain * phong * (P->dt * rho * boost);
  const float transparency = report_extinction(lut, P, rho) * boost;
  return (float4)(colour, clamp(1.0f - transparency, 0.0f, 1.0f));
}

/* VTK-style surface shading of a base colour: normal from the negative gradient, optionally
 * flipped towards the viewer (two-sided), ambient + diffuse * base + specular, the light's terms
 * scaled by the transmittance T. */
inline float3 shade_surface(__constant RenderParams* P, float3 p, float3 view_dir, float3 base, float3 g, float T) {
  if (!(P->shading_flags & VR_SHADE_LIGHTING)) return base;
  const float g_norm = fast_norm(g);
  float3 colour = P->ambient * base;
  if (g_norm > VR_MIN_GRADIENT_NORM) {
    float3 N = -g / g_norm;
    const float3 V = -view_dir;
    if ((P->shading_flags & VR_SHADE_TWO_SIDED) && dot(N, V) < 0.0f) N = -N;
    const float2 nl_rv = phong_cosines(P, p, view_dir, N);
    const float diffuse = P->diffuse * fmax(nl_rv.x, 0.0f);
    const float specular = nl_rv.x > 0.0f ? P->specular * pow_int(fmax(nl_rv.y, 0.0f), VR_SPECULAR_POWER) : 0.0f;
    colour += T * P->light_color.xyz * (diffuse * base + (float3)(specular));
  }
  return colour;
}

/* Maps a projected density (MIP, MinIP, average, isosurface colour) to straight RGBA. */
inline float4 classify_value(__global const float4* lut, __constant RenderParams* P, float v) {
#if VR_MODE_CLASSIFIER == VR_CLASSIFIER_TF
  return tf_lookup(lut, P->tf_size, v);
#else
  return (float4)(jet_colormap(v), 1.0f);
#endif
}

/* A projection's pixel, premultiplied, from its value v over n samples (v is the sum for the
 * average): the one writer for render_image and, with bricks, classify_projection. */
inline float4 projection_rgba(__global const float4* lut, __constant RenderParams* P, float v, int n) {
  if (n <= 0) return (float4)(0.0f);
#if VR_MODE_BLEND == VR_BLEND_AVERAGE
  v /= (float)n;
#endif
  const float4 c = classify_value(lut, P, v);
  return (float4)(c.xyz * c.w, c.w);
}

/* Whether the brick owns the sample at p (VR_MODE_BRICK; RenderParams.own_min). */
inline int brick_owns(__constant RenderParams* P, float3 p) {
  return all(p >= P->own_min.xyz) && all(p < P->own_max.xyz);
}

__kernel void render_image(__global const float* volume_buffer, __global const float4* gradient_density,
                           __global const float4* lut, __global const uchar* macro_leap_codes,
                           __global const float* light_volume, __constant RenderParams* P, __global float4* image,
                           __global uint2* sample_counts
#if VR_MODE_DEPTH
                           , __global float* depth_out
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

  /* Primary ray through the pixel centre. */
  const float x = (2.0f * ((float)px + 0.5f) / (float)W - 1.0f) * P->camera.aspect;
  const float y = 1.0f - 2.0f * ((float)py + 0.5f) / (float)H;
#if VR_MODE_PROJECTION == VR_PROJECTION_ORTHOGRAPHIC
  const float3 o = P->camera.position.xyz + P->ortho_half_height * (x * P->camera.right.xyz + y * P->camera.up.xyz);
  const float3 d = P->camera.forward.xyz;
#else
  const float3 o = P->camera.position.xyz;
  const float3 d = normalize(P->camera.forward.xyz +
                             P->camera.tan_half_fov * (x * P->camera.right.xyz + y * P->camera.up.xyz));
#endif

  float3 C = (float3)(0.0f);
  float A = 0.0f;
  float depth = INFINITY;
  uint primary_samples = 0, shadow_samples = 0;
  float t_near, t_far;
  if (ray_box_intersect(o, d, P->clip_min.xyz, P->clip_max.xyz, &t_near, &t_far)) {
    const float t_start = fmax(t_near, 0.0f);
#if VR_MODE_JITTER
    const float j = jitter_offset((uint)px, (uint)py, (uint)P->frame_index);
#else
    const float j = 0.0f;
#endif
    /* Samples at t_start + (j + k) dt while inside: k = 0 .. floor((t_far - t_start)/dt - j). */
    const float span = (t_far - t_start) / P->dt - j;
    const int count = span >= 0.0f ? (int)span + 1 : 0;
#if VR_MODE_BRICK
    /* The samples k_lo .. k_hi-1 cover the owned box (cut by the clipped box) with two samples
     * of margin on each side, for rounding; brick_owns decides each one. */
    int k_lo = count, k_hi = count;
    {
      const float3 bmin = fmax(P->own_min.xyz, P->clip_min.xyz), bmax = fmin(P->own_max.xyz, P->clip_max.xyz);
      float b_near, b_far;
      if (ray_box_intersect(o, d, bmin, bmax, &b_near, &b_far)) {
        k_lo = (int)clamp(floor((b_near - t_start) / P->dt - j) - 2.0f, 0.0f, (float)count);
        k_hi = (int)clamp(ceil((b_far - t_start) / P->dt - j) + 2.0f, 0.0f, (float)count);
      }
    }
#else
    const int k_lo = 0, k_hi = count;
#endif

#if VR_MODE_BLEND == VR_BLEND_COMPOSITE
    /* Samples are visited in compositing order by their rank m: forward k = m, backward
     * k = count-1-m, sample m at distance m dt from the first one. With skipping, the ray leaps
     * cell by cell (or empty cube by empty cube) in the same order, each step taking the samples
     * before its exit; those of empty cubes are jumped over. A sample that rounding places in a
     * neighbouring cell lies within far less than a voxel of it, and each cell's min/max covers
     * one voxel beyond its faces, so skipping stays conservative. Positions are always
     * t_start + (k + j) dt, so the image is the same with or without skipping. */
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
    while (m < m_hi && !terminated) {
      int m_end = m_hi;
      if (skipping) {
        int empty;
        const float e = macrocell_leap(macro_leap_codes, P, &walk, m, &empty);
        /* The samples before the exit; at least sample m itself, which lies in the first cell
         * (up to rounding), so every step makes progress. */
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
#if VR_MODE_BRICK
        if (!brick_owns(P, o + t * d)) continue;
#endif
        ++primary_samples;
        /* Classify from density first: a sample that contributes nothing (zero density for the
         * report's classifier, zero opacity for a TF) never fetches its gradient. The cell comes
         * from the ray in voxel coordinates (one multiply-add); p is needed for shading only. */
#if VR_MODE_BRICK
        const VolCell cell = vol_cell_at(&P->volume, (u_origin + t * u_dir) - P->brick_lo.xyz); /* grid_coords */
#else
        const VolCell cell = vol_cell_at(&P->volume, u_origin + t * u_dir);
#endif
        const float rho = cell_density(VR_KERNEL_DENSITY, P, cell);
#if VR_MODE_CLASSIFIER == VR_CLASSIFIER_TF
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
            rgb = shade_surface(P, p, d, rgb, g, light_transmittance(density, light_volume, P, p, &shadow_samples));
        }
        const float4 src = (float4)(rgb * a, a); /* premultiplied */
#else
        if (!(rho > 0.0f)) continue;
        const float3 p = o + t * d;
        const float4 src = classify_report(density, light_volume, lut, P, p, d, rho,
                                           cell_gradient(density, gradient_density, P, cell), &shadow_samples);
#endif
#if VR_MODE_COMPOSITE == VR_COMPOSITE_FORWARD
        C += (1.0f - A) * src.xyz;
        A += (1.0f - A) * src.w;
#if VR_MODE_DEPTH
        if (A >= P->depth_threshold && depth == INFINITY) depth = t;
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
    }

#elif VR_MODE_BLEND == VR_BLEND_ISOSURFACE
    /* First sample at or above the iso value; refine between it and the previous sample. */
    /* With bricks the samples of the margin are read too (unowned): the one before the first
     * owned sample brackets a hit there, as in the undivided ray (ghost layers hold it). */
    float prev_t = t_start, prev_rho = 0.0f;
    for (int k = k_lo; k < k_hi; ++k) {
      const float t = t_start + ((float)k + j) * P->dt;
      const float rho = sample_density(VR_KERNEL_DENSITY, P, o + t * d);
#if VR_MODE_BRICK
      const int owned = brick_owns(P, o + t * d);
      primary_samples += owned ? 1u : 0u;
#else
      const int owned = 1;
      ++primary_samples;
#endif
      if (owned && rho >= P->iso_value) {
        float t_hit = t;
        if (k > 0) {
          float lo = prev_t, hi = t, rho_lo = prev_rho, rho_hi = rho;
          for (int r = 0; r < VR_ISO_REFINE_STEPS; ++r) {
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
        C = shade_surface(P, p, d, base.xyz, g, light_transmittance(density, light_volume, P, p, &shadow_samples));
        A = 1.0f;
        depth = t_hit;
        break;
      }
      prev_t = t;
      prev_rho = rho;
    }

#else
    /* Projections: one value per ray, then classified. */
    float v = VR_MODE_BLEND == VR_BLEND_MINIP ? INFINITY : (VR_MODE_BLEND == VR_BLEND_MIP ? -INFINITY : 0.0f);
    int n = 0;
    for (int k = k_lo; k < k_hi; ++k) {
      const float t = t_start + ((float)k + j) * P->dt;
#if VR_MODE_BRICK
      if (!brick_owns(P, o + t * d)) continue;
#endif
      ++n;
      const float rho = sample_density(VR_KERNEL_DENSITY, P, o + t * d);
#if VR_MODE_DEPTH && VR_MODE_BLEND == VR_BLEND_MIP
      if (rho > v) { /* the first sample of the maximum */
        v = rho;
        depth = t;
      }
#elif VR_MODE_DEPTH && VR_MODE_BLEND == VR_BLEND_MINIP
      if (rho < v) {
        v = rho;
        depth = t;
      }
#elif VR_MODE_BLEND == VR_BLEND_MIP
      v = fmax(v, rho);
#elif VR_MODE_BLEND == VR_BLEND_MINIP
      v = fmin(v, rho);
#else
      v += rho;
#if VR_MODE_DEPTH
      if (rho > 0.0f && depth == INFINITY) depth = t; /* the first non-empty sample */
#endif
#endif
    }
    primary_samples = (uint)n;
#if VR_MODE_BRICK
    /* The raw value for the ranks' reduction (max, min or sum, and the sample count). */
    C = (float3)(v, (float)n, 0.0f);
#else
    const float4 c = projection_rgba(lut, P, v, n);
    C = c.xyz;
    A = c.w;
#endif
#endif
  }
  image[(size_t)py * (size_t)W + (size_t)px] = (float4)(C, A);
  sample_counts[(size_t)py * (size_t)W + (size_t)px] = (uint2)(primary_samples, shadow_samples);
#if VR_MODE_DEPTH
  depth_out[(size_t)py * (size_t)W + (size_t)px] = depth;
#else
  (void)depth;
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
