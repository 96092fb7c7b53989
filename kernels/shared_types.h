/* Data layouts shared by the host (C++) and the device (OpenCL C). Only layouts live here, never
 * algorithms: the scalar reference is written separately so that comparing it with the kernels
 * catches real bugs. Rules: no float3 (16 bytes on the device, 12 as glm::vec3), no bool or
 * size_t, explicit padding to 16-byte groups, and host-side size/offset checks (tests also
 * compare them with a device-side probe kernel). */
#ifndef VOLRENDER_SHARED_TYPES_H
#define VOLRENDER_SHARED_TYPES_H

#ifdef __OPENCL_VERSION__
typedef float vr_float;
typedef int vr_int;
typedef float4 vr_float4;
typedef int4 vr_int4;
#define VR_NAMESPACE_BEGIN
#define VR_NAMESPACE_END
#else
#include <cstdint>
#define VR_NAMESPACE_BEGIN \
  namespace vr {           \
  namespace gpu {
#define VR_NAMESPACE_END \
  }                      \
  }
#endif

VR_NAMESPACE_BEGIN
#ifndef __OPENCL_VERSION__
/* Standard C++ types of the device's sizes and alignments (OpenCL C: float and int are 32-bit,
 * float4/int4 16-byte aligned), so the scene and the reference build without OpenCL headers. */
typedef float vr_float;
typedef int32_t vr_int;
typedef struct alignas(16) {
  float s[4];
} vr_float4;
typedef struct alignas(16) {
  int32_t s[4];
} vr_int4;
static_assert(sizeof(vr_float4) == 16 && alignof(vr_float4) == 16, "float4 layout");
static_assert(sizeof(vr_int4) == 16 && alignof(vr_int4) == 16, "int4 layout");
#endif

/* Interpolation, compositing and shadow modes (RenderParams.interp/composite/shadows). */
#define VR_INTERP_NEAREST 0
#define VR_INTERP_TRILINEAR 1
#define VR_COMPOSITE_FORWARD 0
#define VR_COMPOSITE_BACKWARD 1
#define VR_SHADOWS_NONE 0
#define VR_SHADOWS_RAYS 1
#define VR_SHADOWS_VOLUME 2 /* a precomputed light transmittance grid, sampled trilinearly */
#define VR_CLASSIFIER_REPORT 0
#define VR_CLASSIFIER_TF 1
#define VR_CLASSIFIER_MEDIA 2 /* a participating medium: extinction, single scattering, emission */
#define VR_BLEND_COMPOSITE 0
#define VR_BLEND_MIP 1
#define VR_BLEND_MINIP 2
#define VR_BLEND_AVERAGE 3
#define VR_BLEND_ISOSURFACE 4
#define VR_PROJECTION_PERSPECTIVE 0
#define VR_PROJECTION_ORTHOGRAPHIC 1
#define VR_GRADIENTS_STORED 0     /* precomputed per voxel, packed with the density (20 bytes a voxel) */
#define VR_GRADIENTS_ON_THE_FLY 1 /* from the density at each shaded sample (4 bytes a voxel) */
#define VR_DENSITY_BUFFER 0 /* primary-ray densities interpolated in code from the float buffer */
#define VR_DENSITY_IMAGE 1  /* ... read from a 3-D image with the device's sampler (texture units) */
#define VR_STORAGE_DENSE 0  /* the volume as x-fastest buffers over the whole box */
#define VR_STORAGE_BRICKS 1 /* an index of 8^3 bricks, constants and an atlas (kernels/common.cl) */

/* Shading switches of the tf classifier and the isosurface (RenderParams.shading_flags). */
#define VR_SHADE_LIGHTING 1         /* ambient/diffuse/specular; off: the TF colour alone */
#define VR_SHADE_TWO_SIDED 2        /* flip normals that face away from the viewer (VTK default) */
#define VR_SHADE_GRADIENT_OPACITY 4 /* scale opacity by |g| / g_max */

/* Macrocell edge in voxel steps for empty-space skipping (measurements: render/params.h). */
#define VR_MACROCELL_SIZE 8

/* A shadow ray stops once the light's transmittance has fallen below exp(-this) = 1.2e-4 in every
 * channel (docs/conventions.md "Shadow rays"): what it would still let through is under half
 * an 8-bit step after sRGB encoding (12.92 x 1.2e-4 x 255 = 0.41), and in dense smoke most of a
 * shadow ray's samples lay beyond it. */
#define VR_SHADOW_DEPTH_CUTOFF 9.0f

/* Brick edge in voxel steps of VR_STORAGE_BRICKS: bricks are the macrocells (one min/max each). */
#define VR_BRICK_SIZE VR_MACROCELL_SIZE

/* At most this many buffers (pages) hold a brick atlas larger than the device's largest
 * allocation (VR_BRICK_PAGED, kernels/common.cl). */
#define VR_BRICK_MAX_PAGES 8

/* Bisection steps that refine an isosurface hit between two samples. */
#define VR_ISO_REFINE_STEPS 8

/* --preintegrate: entries per axis of the pre-integration table (front and back density of a
 * segment, each over [0, 1]; host/render/lut.h). */
#define VR_PREINT_SIZE 256

/* Below this gradient norm (world units) a sample has no usable normal: it gets ambient light
 * only, no diffuse or specular term. */
#define VR_MIN_GRADIENT_NORM 1e-6f

/* A volume on the world grid: voxel (i,j,k) sits at origin + (i,j,k)*spacing; densities are
 * stored x-fastest, index = i + nx*(j + ny*k). */
typedef struct VolumeDesc {
  vr_int4 dims;          /* nx, ny, nz, unused */
  vr_float4 origin;      /* world position of voxel (0,0,0); w unused */
  vr_float4 spacing;     /* world distance between neighbouring voxels per axis; w unused */
  vr_float4 inv_spacing; /* 1/spacing (0 on an axis with a single voxel) */
  vr_float4 box_min;     /* = origin */
  vr_float4 box_max;     /* = origin + (dims-1)*spacing */
  vr_float max_gradient_norm;
  vr_int pad0, pad1, pad2;
} VolumeDesc;

/* Pinhole camera: pixel (px,py), row 0 at the top, looks along
 * normalize(forward + x*right + y*up), x = (2(px+0.5)/W - 1) tan(fov/2) W/H,
 * y = (1 - 2(py+0.5)/H) tan(fov/2). */
typedef struct CameraDesc {
  vr_float4 position;
  vr_float4 forward;
  vr_float4 right;
  vr_float4 up;
  vr_float tan_half_fov;
  vr_float aspect; /* W/H */
  vr_int width;
  vr_int height;
} CameraDesc;

/* Everything the ray-march kernel needs besides the volume buffers. The modes (interpolation,
 * compositing, shadows, classifier, blend, projection, jitter) are not here: they are compiled
 * into the program as VR_MODE_* defines, so the sample loop carries no mode branches. */
typedef struct RenderParams {
  VolumeDesc volume;
  CameraDesc camera;
  vr_float4 light_position; /* world; w unused */
  vr_float4 light_color;    /* linear RGB; w unused */
  vr_float4 clip_min;       /* the box after clipping planes: rays are clipped to it */
  vr_float4 clip_max;
  vr_float dt;              /* primary step, world units */
  vr_float shadow_dt;       /* shadow-ray step, world units */
  vr_float gain;            /* G of the report's classifier */
  vr_float gradient_boost;  /* gamma of the report's classifier */
  vr_float ambient;
  vr_float diffuse;  /* tf classifier and isosurface */
  vr_float specular; /* tf classifier and isosurface */
  vr_float kappa;    /* shadow extinction coefficient */
  vr_float early_termination; /* forward compositing stops once A >= this; >= 1 disables */
  vr_float iso_value;         /* isosurface blend: density of the surface */
  vr_float ortho_half_height; /* orthographic projection: half the view height, world units */
  vr_int shading_flags;  /* VR_SHADE_* */
  vr_int tf_size;        /* entries of the transfer-function lookup table */
  vr_int frame_index;    /* seeds the jitter hash */
  /* tf classifier: densities below this have zero opacity (the table's leading zeros), so the
   * sample loop skips their table lookup; -inf when there is no such range. */
  vr_float tf_zero_below;
  /* VR_MODE_DEPTH with compositing: the depth is the first sample where the accumulated
   * opacity reaches this. (The Phong exponents are program defines, VR_SHININESS/...POWER.) */
  vr_float depth_threshold;
  /* Empty-space skipping: macrocell grid dims; w = cell edge in voxel steps (0 = no skipping).
   * Cell c spans voxel coordinates [c*w, (c+1)*w]; its min/max covers voxels
   * [max(c*w-1, 0), min((c+1)*w+1, n-1)] on each axis, both ends included. */
  vr_int4 macro_dims;
  VolumeDesc light_grid; /* the light transmittance grid of VR_SHADOWS_VOLUME */
  /* Sort-last bricks (VR_MODE_BRICK, volrender-mpi --distribute bricks): the part of world space
   * this brick owns, half-open on every axis: a sample at p is taken iff own_min <= p < own_max
   * (+-VR_BRICK_UNBOUNDED at the whole volume's faces), so the bricks partition space and each
   * sample of the whole ray is taken by exactly one brick. clip_min/clip_max stay the whole
   * (clipped) volume's box, so t_start and every sample position are the undivided ray's; the
   * volume descriptor is the brick's (plus ghost layers), which the fetches read. */
  vr_float4 own_min;
  vr_float4 own_max;
  /* VR_MODE_BRICK: the whole grid's origin and the whole-grid index of the brick's voxel 0 (as
   * floats): primary samples take their voxel coordinates in the whole grid, less brick_lo (an
   * exact subtraction), so they equal one process's bit for bit. */
  vr_float4 whole_origin;
  vr_float4 brick_lo;
  /* VR_STORAGE_BRICKS: bricks per axis (= macro_dims.xyz; w unused) and where the parts of the
   * brick buffer start, in floats: x = the constant table, y = the atlas (the index is at 0);
   * z: with VR_BRICK_PAGED, log2 of the slots a page holds (the atlas is then in the pages). */
  vr_int4 brick_grid;
  vr_int4 brick_layout;
  /* VR_LIGHT_DIRECTIONAL (--light-dir): the unit vector towards the light; w unused. */
  vr_float4 light_direction;
  /* VR_CLASSIFIER_MEDIA (docs/media.md), per unit density per world unit, RGB (w unused): the
   * extinction sigma_t / density = absorb + scatter, and the scattering sigma_s / density. */
  vr_float4 media_extinction;
  vr_float4 media_scatter;
  vr_float phase_g;        /* Henyey-Greenstein asymmetry in (-1, 1) */
  vr_float emission_scale; /* emitted radiance per world unit at t = 1 */
  vr_float emission_lo;    /* the channel value at t = 0 */
  vr_float emission_inv_width; /* 1 / (hi - lo): t = clamp((value - lo) * this, 0, 1) */
  /* Shadow rays stop once their density sum (shadow_density_sum) exceeds this:
   * VR_SHADOW_DEPTH_CUTOFF / (shadow_dt x the least extinction per unit density: kappa, or
   * under media the smallest channel of media_extinction); +inf where that extinction is 0. */
  vr_float shadow_sum_limit;
  vr_float pad_end0, pad_end1, pad_end2;
} RenderParams;

/* The owned box's bound at a face of the whole volume: finite, so the comparisons hold under any
 * floating-point build options. */
#define VR_BRICK_UNBOUNDED 3.0e38f

VR_NAMESPACE_END

#ifndef __OPENCL_VERSION__
#include <cstddef>
static_assert(sizeof(vr::gpu::VolumeDesc) == 112, "VolumeDesc layout");
static_assert(offsetof(vr::gpu::VolumeDesc, max_gradient_norm) == 96, "VolumeDesc layout");
static_assert(sizeof(vr::gpu::CameraDesc) == 80, "CameraDesc layout");
static_assert(sizeof(vr::gpu::RenderParams) == 624, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, shadow_sum_limit) == 608, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, light_direction) == 544, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, phase_g) == 592, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, own_min) == 448, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, brick_grid) == 512, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, light_grid) == 336, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, camera) == 112, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, light_position) == 192, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, clip_max) == 240, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, dt) == 256, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, shading_flags) == 300, "RenderParams layout");
static_assert(offsetof(vr::gpu::RenderParams, frame_index) == 308, "RenderParams layout");
#endif

#endif /* VOLRENDER_SHARED_TYPES_H */
