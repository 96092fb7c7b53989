/* What one sample of a ray needs, for every stage of the ray march: the density fetch (buffer,
 * bricks or 3-D image), the gradient (stored or on the fly), the light reaching the sample, the
 * classifiers (the report's colormap + Phong, a 1-D transfer function with VTK-style shading) and
 * the types the stages pass: RaySpan in, MarchResult out.
 * Program text (host/render/raymarch_program.cpp, one list): shared_types.h, common.cl, this file,
 * preintegrate.cl, march_composite.cl, march_projection.cl, march_isosurface.cl, march_media.cl, raymarch.cl. The host
 * appends all four stages to every program, and render_image's one `#if VR_MODE_BLEND` calls one of them
 * (the others are static and never emitted), so the text is the same for every mode and the
 * stage tests reach each stage from one program.
 * Modes are compile-time switches (VR_MODE_*, set by the host), so the sample loops have no mode
 * branches; the defaults below let the files compile on their own. */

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
 * +inf where none: docs/conventions.md) into `depth_out`. Compiled in only when asked for. */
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
#define VR_KERNEL_DENSITY density_image /* the stages' fetch argument (VR_IMAGE_PARAM) */
#else
#define VR_DENSITY_SOURCE VolumeSource density_values
#define VR_DENSITY_ARG density_values
#define VR_KERNEL_DENSITY density
#endif
/* The stages' trailing parameter for the density image (an image cannot be a struct member or
 * a pointer's target, so it travels as its own argument). */
#if VR_MODE_DENSITY == VR_DENSITY_IMAGE
#define VR_IMAGE_PARAM , __read_only image3d_t density_image
#define VR_IMAGE_ARG , density_image
#else
#define VR_IMAGE_PARAM
#define VR_IMAGE_ARG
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
 * towards the light (towards_light), V = -view_dir and
 * R = 2 (N.L) N - L. With the light at the eye (VR_LIGHT_AT_EYE: a headlight with a perspective
 * camera) p lies on a ray from the light, so L = V and R.V = 2 (N.V)^2 - 1: no normalisation
 * per sample. */
/* The unit vector from p towards the light: the directional light's (VR_LIGHT_DIRECTIONAL), or
 * towards the point light; a sample at the point light itself is lit along the view ray (no
 * 0/0). */
inline float3 towards_light(__constant RenderParams* P, float3 p, float3 view_dir) {
#if VR_LIGHT_DIRECTIONAL
  return P->light_direction.xyz;
#else
  const float3 to_light = P->light_position.xyz - p;
  const float length2 = dot(to_light, to_light);
  return length2 > 0.0f ? to_light * rsqrt(length2) : -view_dir;
#endif
}

inline float2 phong_cosines(__constant RenderParams* P, float3 p, float3 view_dir, float3 N) {
#if VR_LIGHT_AT_EYE
  const float n_dot_l = -dot(N, view_dir);
  return (float2)(n_dot_l, 2.0f * n_dot_l * n_dot_l - 1.0f);
#else
  const float3 L = towards_light(P, p, view_dir);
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


/* The samples of one ray as render_image lays them out: sample k at t = t_start + (k + j) dt
 * for k = 0 .. count-1 (the clipped box's), of which a stage takes k_lo .. k_hi-1: all of them
 * alone, and with VR_MODE_BRICK those near the owned box (brick_owns decides each one). */
typedef struct RaySpan {
  float3 o, d;   /* origin and unit direction */
  float t_start; /* where the ray enters the clipped box (0 from inside) */
  float t_end;   /* where it leaves it */
  float j;       /* the jitter offset in [0, 1), 0 without jitter */
  int hit;       /* whether the ray crosses the clipped box at all */
  int count, k_lo, k_hi;
} RaySpan;

/* What a stage gives render_image for its pixel: premultiplied colour C and opacity A, the depth
 * (+inf where none; written with VR_MODE_DEPTH only) and the samples it took, which the host sums
 * for `volrender bench`. */
typedef struct MarchResult {
  float3 C;
  float A;
  float depth;
  uint primary_samples, shadow_samples;
} MarchResult;

inline MarchResult march_nothing(void) {
  MarchResult r;
  r.C = (float3)(0.0f);
  r.A = 0.0f;
  r.depth = INFINITY;
  r.primary_samples = 0;
  r.shadow_samples = 0;
  return r;
}
