/* Device helpers shared by the ray-march kernels: ray-box intersection and volume sampling.
 *
 * Conventions (the same as host/volume/volume.h; the scalar reference in host/reference/
 * implements them independently):
 * - Voxel (i,j,k) is a sample point at origin + (i,j,k)*spacing; the box is
 *   [origin, origin + (n-1)*spacing]. Voxel coordinates u = (p - origin) / spacing.
 * - Boundary: positions are clamped to the box, so nothing is ever read out of bounds.
 * - Trilinear: cell i0 = floor(u) clamped to [0, n-2], weight f = u - i0 clamped to [0,1]; an
 *   axis with one voxel has i0 = i1 = 0. Nearest: the closest of the cell's 8 corners
 *   (f >= 0.5 takes the upper corner, so ties go up).
 * - Gradients are precomputed per voxel (gradient.cl) and interpolated like densities.
 * - Ray samples sit at t_start + k*dt, k = 0 .. floor((t_end - t_start)/dt), t_start = max(t_near, 0):
 *   the first sample is at the entry point (left end points, no midpoint offset). */

/* Slab test, all three axes at once. Axis-parallel rays (d == 0 on an axis) are handled
 * explicitly: the quotients of such an axis are replaced, not trusted to be +-inf (fast-math
 * builds may not honour inf/NaN arithmetic). An empty box (bmin > bmax on some axis: clipping
 * intervals that do not meet, or lie outside the volume) is missed by every ray; fmin/fmax below
 * would otherwise swap its inverted interval into a slab. Returns 0 on a miss. */
inline int ray_box_intersect(float3 o, float3 d, float3 bmin, float3 bmax, float* t_near, float* t_far) {
  if (any(bmin > bmax)) return 0;
  const int3 parallel = d == 0.0f;
  if (any(parallel & (o < bmin | o > bmax))) return 0;
  const float3 ta = (bmin - o) / d, tb = (bmax - o) / d;
  const float3 lo = select(fmin(ta, tb), (float3)(-INFINITY), parallel);
  const float3 hi = select(fmax(ta, tb), (float3)(INFINITY), parallel);
  const float t0 = fmax(fmax(lo.x, lo.y), lo.z), t1 = fmin(fmin(hi.x, hi.y), hi.z);
  *t_near = t0;
  *t_far = t1;
  return t1 >= fmax(t0, 0.0f);
}

/* Trilinear cell of position p: lower corner index and weights. */
typedef struct VolCell {
  int i0, j0, k0; /* lower corner */
  int di, dj, dk; /* index offset to the upper corner on each axis (0 on a one-voxel axis) */
  float3 f;       /* weights of the upper corners */
} VolCell;

/* The cell at voxel coordinates u. */
inline VolCell vol_cell_at(__constant VolumeDesc* v, float3 u) {
  const int3 n = v->dims.xyz;
  /* Truncation instead of floor: they differ only for negative u, which the clamp maps to 0
   * either way, and floor is a libm-style sequence on some devices (15 instructions on PoCL). */
  const int3 c = clamp(convert_int3(u), (int3)(0), max(n - 2, (int3)(0)));
  VolCell cell;
  cell.i0 = c.x;
  cell.j0 = c.y;
  cell.k0 = c.z;
  cell.f = clamp(u - convert_float3(c), 0.0f, 1.0f);
  cell.di = n.x > 1 ? 1 : 0;
  cell.dj = n.y > 1 ? n.x : 0;
  cell.dk = n.z > 1 ? n.x * n.y : 0;
  return cell;
}

inline VolCell vol_cell(__constant VolumeDesc* v, float3 p) {
  return vol_cell_at(v, (p - v->origin.xyz) * v->inv_spacing.xyz);
}

inline size_t vol_cell_base(__constant VolumeDesc* v, VolCell c) {
  return (size_t)c.i0 + (size_t)v->dims.x * ((size_t)c.j0 + (size_t)v->dims.y * (size_t)c.k0);
}

/* a + t (b - a): the formula of mix(), written out so that the compiler may fuse it into one
 * multiply-add (OpenCL C contracts expressions by default; PoCL's mix keeps three operations). */
inline float lerp(float a, float b, float t) { return a + t * (b - a); }
inline float3 lerp3(float3 a, float3 b, float t) { return a + t * (b - a); }
inline float4 lerp4(float4 a, float4 b, float t) { return a + t * (b - a); }

/* Trilinear interpolation in a cell found by vol_cell (the ray marcher finds it once per sample
 * for both the density and the gradient). */
/* Trilinear interpolation of the 8 values at d, d + s.x, d + s.y, ... (the cell's corners in a
 * buffer with those strides: the dense volume, or a brick's slot). */
inline float lerp8(__global const float* d, int3 s, float3 f) {
  const float x00 = lerp(d[0], d[s.x], f.x);
  const float x10 = lerp(d[s.y], d[s.y + s.x], f.x);
  const float x01 = lerp(d[s.z], d[s.z + s.x], f.x);
  const float x11 = lerp(d[s.z + s.y], d[s.z + s.y + s.x], f.x);
  return lerp(lerp(x00, x10, f.y), lerp(x01, x11, f.y), f.z);
}

inline float vol_interpolate(__global const float* density, __constant VolumeDesc* v, VolCell c) {
  return lerp8(density + vol_cell_base(v, c), (int3)(c.di, c.dj, c.dk), c.f);
}

inline float4 vol_interpolate4(__global const float4* values, __constant VolumeDesc* v, VolCell c) {
  const size_t b = vol_cell_base(v, c);
  const float4 x00 = lerp4(values[b], values[b + c.di], c.f.x);
  const float4 x10 = lerp4(values[b + c.dj], values[b + c.dj + c.di], c.f.x);
  const float4 x01 = lerp4(values[b + c.dk], values[b + c.dk + c.di], c.f.x);
  const float4 x11 = lerp4(values[b + c.dk + c.dj], values[b + c.dk + c.dj + c.di], c.f.x);
  return lerp4(lerp4(x00, x10, c.f.y), lerp4(x01, x11, c.f.y), c.f.z);
}

inline float vol_sample_trilinear(__global const float* density, __constant VolumeDesc* v, float3 p) {
  return vol_interpolate(density, v, vol_cell(v, p));
}

inline float4 vol_sample_trilinear4(__global const float4* values, __constant VolumeDesc* v, float3 p) {
  return vol_interpolate4(values, v, vol_cell(v, p));
}

/* The gradient at a voxel is the central difference at the nearest interior voxel (the stencil
 * centre clamped to [1, n-2] on every axis; 0 on an axis of fewer than 3 voxels), as
 * gradient.cl stores it. These compute it from the density instead, for the on-the-fly layout. */
inline int vol_stencil_center(int i, int n) { return n >= 3 ? clamp(i, 1, n - 2) : i; }

/* The gradient of voxel (i, j, k) from densities that hold the volume's z-planes from k_first on
 * (the brick builder uploads the volume a slab at a time; 0: the whole volume). */
inline float3 vol_voxel_gradient_planes(__global const float* density, __constant VolumeDesc* v, int i, int j, int k,
                                        int k_first) {
  const int3 n = v->dims.xyz;
  const size_t sy = (size_t)n.x, sz = (size_t)n.x * (size_t)n.y;
  const size_t at = (size_t)vol_stencil_center(i, n.x) + sy * (size_t)vol_stencil_center(j, n.y) +
                    sz * (size_t)(vol_stencil_center(k, n.z) - k_first);
  return (float3)(n.x >= 3 ? (density[at + 1] - density[at - 1]) / (2.0f * v->spacing.x) : 0.0f,
                  n.y >= 3 ? (density[at + sy] - density[at - sy]) / (2.0f * v->spacing.y) : 0.0f,
                  n.z >= 3 ? (density[at + sz] - density[at - sz]) / (2.0f * v->spacing.z) : 0.0f);
}

/* The gradient of voxel (i, j, k) from the density, the same operations as gradient.cl. */
inline float3 vol_voxel_gradient(__global const float* density, __constant VolumeDesc* v, int i, int j, int k) {
  return vol_voxel_gradient_planes(density, v, i, j, k, 0);
}

/* Trilinear interpolation of 8 corners given as (lower x, upper x) pairs per (y, z) corner, x
 * first as everywhere. */
inline float trilerp2(float2 y0z0, float2 y1z0, float2 y0z1, float2 y1z1, float3 f) {
  return lerp(lerp(lerp(y0z0.x, y0z0.y, f.x), lerp(y1z0.x, y1z0.y, f.x), f.y),
             lerp(lerp(y0z1.x, y0z1.y, f.x), lerp(y1z1.x, y1z1.y, f.x), f.y), f.z);
}

/* The interior case below: b is the cell's corner (x0, y0, z0) in a buffer of row stride sy and
 * plane stride sz (the dense volume, or a brick's slot). */
inline float3 gradient_interior(__global const float* b, size_t sy, size_t sz, VolCell c, float3 spacing) {
  /* r_yz holds x0-1 .. x0+2 on the row of corner (y, z). */
  const float4 r00 = vload4(0, b - 1), r10 = vload4(0, b + sy - 1), r01 = vload4(0, b + sz - 1),
               r11 = vload4(0, b + sy + sz - 1);
  /* The rows before and after the cell: y0-1 and y0+2 (per z), z0-1 and z0+2 (per y). */
  const float2 ym0 = vload2(0, b - sy), yp0 = vload2(0, b + 2 * sy), ym1 = vload2(0, b - sy + sz),
               yp1 = vload2(0, b + 2 * sy + sz);
  const float2 zm0 = vload2(0, b - sz), zp0 = vload2(0, b + 2 * sz), zm1 = vload2(0, b - sz + sy),
               zp1 = vload2(0, b + 2 * sz + sy);
  const float3 diff = (float3)(
      trilerp2(r00.zw - r00.xy, r10.zw - r10.xy, r01.zw - r01.xy, r11.zw - r11.xy, c.f),
      trilerp2(r10.yz - ym0, yp0 - r00.yz, r11.yz - ym1, yp1 - r01.yz, c.f),
      trilerp2(r01.yz - zm0, r11.yz - zm1, zp0 - r00.yz, zp1 - r10.yz, c.f));
  return diff / (2.0f * spacing);
}

/* Trilinear interpolation of the voxel gradients over cell c, from the density alone. Interior
 * cells (no stencil clamping, nearly all of them): the 8 corners' central differences from the
 * 32 voxels around the cell in 12 short vector loads, the differences interpolated, then divided
 * by twice the spacing once (interpolation is linear, so this equals interpolating the stored
 * gradients up to rounding). Cells touching a face: the corners' own gradients
 * (vol_voxel_gradient, the stored values exactly), interpolated as vol_interpolate4 does. */
inline float3 vol_gradient_on_the_fly(__global const float* density, __constant VolumeDesc* v, VolCell c) {
  const int3 n = v->dims.xyz;
  if (c.i0 >= 1 && c.i0 <= n.x - 3 && c.j0 >= 1 && c.j0 <= n.y - 3 && c.k0 >= 1 && c.k0 <= n.z - 3)
    return gradient_interior(density + vol_cell_base(v, c), (size_t)n.x, (size_t)n.x * (size_t)n.y, c, v->spacing.xyz);
  const int i0 = c.i0, j0 = c.j0, k0 = c.k0;
  const int i1 = i0 + (c.di ? 1 : 0), j1 = j0 + (c.dj ? 1 : 0), k1 = k0 + (c.dk ? 1 : 0);
  const float3 x00 = lerp3(vol_voxel_gradient(density, v, i0, j0, k0), vol_voxel_gradient(density, v, i1, j0, k0), c.f.x);
  const float3 x10 = lerp3(vol_voxel_gradient(density, v, i0, j1, k0), vol_voxel_gradient(density, v, i1, j1, k0), c.f.x);
  const float3 x01 = lerp3(vol_voxel_gradient(density, v, i0, j0, k1), vol_voxel_gradient(density, v, i1, j0, k1), c.f.x);
  const float3 x11 = lerp3(vol_voxel_gradient(density, v, i0, j1, k1), vol_voxel_gradient(density, v, i1, j1, k1), c.f.x);
  return lerp3(lerp3(x00, x10, c.f.y), lerp3(x01, x11, c.f.y), c.f.z);
}

/* Index of the nearest of the cell's 8 corners. */
inline size_t vol_cell_nearest(__constant VolumeDesc* v, VolCell c) {
  return vol_cell_base(v, c) + (c.f.x >= 0.5f ? (size_t)c.di : 0) + (c.f.y >= 0.5f ? (size_t)c.dj : 0) +
         (c.f.z >= 0.5f ? (size_t)c.dk : 0);
}

inline size_t vol_nearest_index(__constant VolumeDesc* v, float3 p) { return vol_cell_nearest(v, vol_cell(v, p)); }

/* x^n for an integer n in [0, 8191] (the host allows Phong exponents up to 4096) by repeated
 * squaring: no pow/pown in the sample loop. Written out step by step because PoCL's pipeline
 * keeps a loop on n (or on its bits) as a loop; straight-line, with n a compile-time constant
 * (the exponents are defines), it folds into a few multiplications. */
#define VR_POW_INT_STEP(bit) \
  if ((n >> (bit)) & 1) result *= x; \
  x *= x;
inline float pow_int(float x, int n) {
  float result = 1.0f;
  VR_POW_INT_STEP(0) VR_POW_INT_STEP(1) VR_POW_INT_STEP(2) VR_POW_INT_STEP(3) VR_POW_INT_STEP(4)
  VR_POW_INT_STEP(5) VR_POW_INT_STEP(6) VR_POW_INT_STEP(7) VR_POW_INT_STEP(8) VR_POW_INT_STEP(9)
  VR_POW_INT_STEP(10) VR_POW_INT_STEP(11) VR_POW_INT_STEP(12)
  return result;
}
#undef VR_POW_INT_STEP

#ifndef VR_MODE_STORAGE
#define VR_MODE_STORAGE VR_STORAGE_DENSE
#endif
#ifndef VR_MODE_GRADIENTS
#define VR_MODE_GRADIENTS VR_GRADIENTS_STORED
#endif

/* Brick storage (VR_STORAGE_BRICKS; built by host/render/bricks.cpp and kernels/bricks.cl). The
 * volume is one float buffer: an index word per brick (uint bits; the brick of cell (i0, j0, k0)
 * is (i0, j0, k0) / VR_BRICK_SIZE, x-fastest), a table of constants, then the atlas. An index
 * word with the high bit set names a constant (every voxel any sample of the brick can touch
 * has that value, so its gradients are all 0); otherwise it is the brick's atlas slot. A slot
 * holds VR_BRICK_SLOT^3 voxels x-fastest from voxel brick*VR_BRICK_SIZE - VR_BRICK_APRON_LO:
 * stored gradients keep (gx, gy, gz, density) over 9^3 (the cell corners reach one voxel above),
 * on-the-fly ones the density over 11^3 (their stencils reach one below and two above), so a
 * sample reads its own brick only. Stencil clamping at the faces uses global coordinates, as
 * the dense path does; apron voxels beyond the volume are never read.
 * VR_BRICK_PAGED: the atlas exceeds the device's largest allocation, so it is split over up to
 * VR_BRICK_MAX_PAGES buffers (pages) of 2^brick_layout.z slots each; the first buffer then holds
 * the index and the constants only, and slot s lies in page s >> z at s & (2^z - 1). */
#if VR_MODE_GRADIENTS == VR_GRADIENTS_ON_THE_FLY
#define VR_BRICK_APRON_LO 1
#define VR_BRICK_SLOT (VR_BRICK_SIZE + 3)
#define VR_BRICK_WORDS 1 /* floats a voxel */
#else
#define VR_BRICK_APRON_LO 0
#define VR_BRICK_SLOT (VR_BRICK_SIZE + 1)
#define VR_BRICK_WORDS 4
#endif
#define VR_BRICK_SLOT_FLOATS (VR_BRICK_SLOT * VR_BRICK_SLOT * VR_BRICK_SLOT * VR_BRICK_WORDS)
#define VR_BRICK_CONSTANT 0x80000000u
#ifndef VR_BRICK_PAGED
#define VR_BRICK_PAGED 0
#endif

/* What the kernels read the volume from: a float buffer (the dense density, or the one brick
 * buffer), or with pages the index buffer and the pages, gathered by the kernel entry. */
#if VR_MODE_STORAGE == VR_STORAGE_BRICKS && VR_BRICK_PAGED
typedef struct BrickPages {
  __global const float* index;
  __global const float* page[VR_BRICK_MAX_PAGES];
} BrickPages;
typedef const BrickPages* VolumeSource;
/* The pages as the last kernel arguments, and the source a kernel entry makes of them. */
#define VR_BRICK_PAGE_PARAMS                                                                                     \
  , __global const float *page0, __global const float *page1, __global const float *page2,                    \
      __global const float *page3, __global const float *page4, __global const float *page5,                 \
      __global const float *page6, __global const float *page7
#define VR_VOLUME_SOURCE(buffer, name)                                                                         \
  const BrickPages name##_pages = {buffer, {page0, page1, page2, page3, page4, page5, page6, page7}};          \
  const VolumeSource name = &name##_pages
#else
typedef __global const float* VolumeSource;
#define VR_BRICK_PAGE_PARAMS
#define VR_VOLUME_SOURCE(buffer, name) const VolumeSource name = buffer
#endif

/* The index word of cell c's brick. */
inline uint brick_entry(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  const uint b = (uint)c.i0 / VR_BRICK_SIZE +
                 (uint)P->brick_grid.x * ((uint)c.j0 / VR_BRICK_SIZE + (uint)P->brick_grid.y * ((uint)c.k0 / VR_BRICK_SIZE));
#if VR_BRICK_PAGED
  return as_uint(bricks->index[b]);
#else
  return as_uint(bricks[b]);
#endif
}

/* A constant's words (the density is the last). */
inline __global const float* brick_constant(VolumeSource bricks, __constant RenderParams* P, uint entry) {
#if VR_BRICK_PAGED
  __global const float* index = bricks->index;
#else
  __global const float* index = bricks;
#endif
  return index + (size_t)P->brick_layout.x + (size_t)(entry & ~VR_BRICK_CONSTANT) * VR_BRICK_WORDS;
}

/* The slot of a non-constant brick. */
inline __global const float* brick_slot(VolumeSource bricks, __constant RenderParams* P, uint entry) {
#if VR_BRICK_PAGED
  const uint shift = (uint)P->brick_layout.z;
  return bricks->page[entry >> shift] + (size_t)(entry & ((1u << shift) - 1u)) * VR_BRICK_SLOT_FLOATS;
#else
  return bricks + (size_t)P->brick_layout.y + (size_t)entry * VR_BRICK_SLOT_FLOATS;
#endif
}

/* Where voxel (i, j, k) of the volume lies in the slot of cell c's brick, in floats. */
inline int brick_voxel_offset(VolCell c, int i, int j, int k) {
  const int li = i - (c.i0 & ~(VR_BRICK_SIZE - 1)) + VR_BRICK_APRON_LO;
  const int lj = j - (c.j0 & ~(VR_BRICK_SIZE - 1)) + VR_BRICK_APRON_LO;
  const int lk = k - (c.k0 & ~(VR_BRICK_SIZE - 1)) + VR_BRICK_APRON_LO;
  return (li + VR_BRICK_SLOT * (lj + VR_BRICK_SLOT * lk)) * VR_BRICK_WORDS;
}

/* Voxel (i, j, k) of the volume in the slot of non-constant brick `entry` of cell c. */
inline __global const float* brick_voxel(VolumeSource bricks, __constant RenderParams* P, uint entry, VolCell c, int i,
                                         int j, int k) {
  return brick_slot(bricks, P, entry) + brick_voxel_offset(c, i, j, k);
}

/* The slot's offsets from a cell's lower corner to its upper corners (0 on one-voxel axes). */
inline int3 brick_strides(VolCell c) {
  return (int3)(c.di ? VR_BRICK_WORDS : 0, c.dj ? VR_BRICK_SLOT * VR_BRICK_WORDS : 0,
                c.dk ? VR_BRICK_SLOT * VR_BRICK_SLOT * VR_BRICK_WORDS : 0);
}


/* The nearest corner of cell c (vol_cell_nearest's rule), as global voxel coordinates. */
inline int3 brick_nearest_voxel(VolCell c) {
  return (int3)(c.i0 + (c.di && c.f.x >= 0.5f ? 1 : 0), c.j0 + (c.dj && c.f.y >= 0.5f ? 1 : 0),
                c.k0 + (c.dk && c.f.z >= 0.5f ? 1 : 0));
}

inline float brick_nearest(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  const uint e = brick_entry(bricks, P, c);
  if (e & VR_BRICK_CONSTANT) return brick_constant(bricks, P, e)[VR_BRICK_WORDS - 1];
  const int3 q = brick_nearest_voxel(c);
  return brick_voxel(bricks, P, e, c, q.x, q.y, q.z)[VR_BRICK_WORDS - 1];
}

#if VR_MODE_GRADIENTS == VR_GRADIENTS_STORED
/* Stored gradients in cell c: vol_interpolate4's operations on the slot (w: the density). */
inline float4 brick_interpolate4(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  const uint e = brick_entry(bricks, P, c);
  if (e & VR_BRICK_CONSTANT) return vload4(0, brick_constant(bricks, P, e));
  __global const float* d = brick_voxel(bricks, P, e, c, c.i0, c.j0, c.k0);
  const int3 s = brick_strides(c);
  const float4 x00 = lerp4(vload4(0, d), vload4(0, d + s.x), c.f.x);
  const float4 x10 = lerp4(vload4(0, d + s.y), vload4(0, d + s.y + s.x), c.f.x);
  const float4 x01 = lerp4(vload4(0, d + s.z), vload4(0, d + s.z + s.x), c.f.x);
  const float4 x11 = lerp4(vload4(0, d + s.z + s.y), vload4(0, d + s.z + s.y + s.x), c.f.x);
  return lerp4(lerp4(x00, x10, c.f.y), lerp4(x01, x11, c.f.y), c.f.z);
}

/* Trilinear density in cell c: the w of the slot's interpolated (gradient, density), so that the
 * marcher's gradient of the same cell is the same loads and lerps, which the compiler merges:
 * one interpolation of 8 float4 per sample instead of 8 strided scalars and then 8 float4
 * (measured: 97 -> 86 instructions per sample and 0.78x -> 0.92x dense's frame time on
 * plume:512, PoCL). Lane w's operations are vol_interpolate's. */
inline float brick_interpolate(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  return brick_interpolate4(bricks, P, c).w;
}

inline float4 brick_nearest4(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  const uint e = brick_entry(bricks, P, c);
  if (e & VR_BRICK_CONSTANT) return vload4(0, brick_constant(bricks, P, e));
  const int3 q = brick_nearest_voxel(c);
  return vload4(0, brick_voxel(bricks, P, e, c, q.x, q.y, q.z));
}
#else
/* vol_voxel_gradient of voxel (i, j, k) of a non-constant brick of cell c, from its slot: the
 * stencil centre is clamped in global coordinates, then read from the slot. */
inline float3 brick_voxel_gradient(VolumeSource bricks, __constant RenderParams* P, uint e, VolCell c, int i,
                                   int j, int k) {
  const int3 n = P->volume.dims.xyz;
  __global const float* d =
      brick_voxel(bricks, P, e, c, vol_stencil_center(i, n.x), vol_stencil_center(j, n.y), vol_stencil_center(k, n.z));
  const int sy = VR_BRICK_SLOT, sz = VR_BRICK_SLOT * VR_BRICK_SLOT;
  return (float3)(n.x >= 3 ? (d[1] - d[-1]) / (2.0f * P->volume.spacing.x) : 0.0f,
                  n.y >= 3 ? (d[sy] - d[-sy]) / (2.0f * P->volume.spacing.y) : 0.0f,
                  n.z >= 3 ? (d[sz] - d[-sz]) / (2.0f * P->volume.spacing.z) : 0.0f);
}

/* vol_gradient_on_the_fly's operations on the slot; a constant brick has gradient 0 (its
 * stencils see one value, so every difference is exactly 0). */
inline float3 brick_gradient_on_the_fly(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  const uint e = brick_entry(bricks, P, c);
  if (e & VR_BRICK_CONSTANT) return (float3)(0.0f);
  const int3 n = P->volume.dims.xyz;
  if (c.i0 >= 1 && c.i0 <= n.x - 3 && c.j0 >= 1 && c.j0 <= n.y - 3 && c.k0 >= 1 && c.k0 <= n.z - 3)
    return gradient_interior(brick_voxel(bricks, P, e, c, c.i0, c.j0, c.k0), VR_BRICK_SLOT,
                             VR_BRICK_SLOT * VR_BRICK_SLOT, c, P->volume.spacing.xyz);
  const int i0 = c.i0, j0 = c.j0, k0 = c.k0;
  const int i1 = i0 + (c.di ? 1 : 0), j1 = j0 + (c.dj ? 1 : 0), k1 = k0 + (c.dk ? 1 : 0);
  const float3 x00 = lerp3(brick_voxel_gradient(bricks, P, e, c, i0, j0, k0), brick_voxel_gradient(bricks, P, e, c, i1, j0, k0), c.f.x);
  const float3 x10 = lerp3(brick_voxel_gradient(bricks, P, e, c, i0, j1, k0), brick_voxel_gradient(bricks, P, e, c, i1, j1, k0), c.f.x);
  const float3 x01 = lerp3(brick_voxel_gradient(bricks, P, e, c, i0, j0, k1), brick_voxel_gradient(bricks, P, e, c, i1, j0, k1), c.f.x);
  const float3 x11 = lerp3(brick_voxel_gradient(bricks, P, e, c, i0, j1, k1), brick_voxel_gradient(bricks, P, e, c, i1, j1, k1), c.f.x);
  return lerp3(lerp3(x00, x10, c.f.y), lerp3(x01, x11, c.f.y), c.f.z);
}

inline float3 brick_nearest_gradient(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  const uint e = brick_entry(bricks, P, c);
  if (e & VR_BRICK_CONSTANT) return (float3)(0.0f);
  const int3 q = brick_nearest_voxel(c);
  return brick_voxel_gradient(bricks, P, e, c, q.x, q.y, q.z);
}

/* Trilinear density in cell c: vol_interpolate's operations on the brick's slot. static, so that
 * PoCL inlines it into the sample loop: as an external inline function it stayed a call with the
 * cell passed on the stack (on-the-fly bricks at plume:128: 133 -> 97 instructions a sample,
 * 32.2 -> 26.3 ms a frame). */
static inline float brick_interpolate(VolumeSource bricks, __constant RenderParams* P, VolCell c) {
  const uint e = brick_entry(bricks, P, c);
  if (e & VR_BRICK_CONSTANT) return brick_constant(bricks, P, e)[0];
  return lerp8(brick_voxel(bricks, P, e, c, c.i0, c.j0, c.k0), brick_strides(c), c.f);
}
#endif

inline float brick_sample_trilinear(VolumeSource bricks, __constant RenderParams* P, float3 p) {
  return brick_interpolate(bricks, P, vol_cell(&P->volume, p));
}

/* 1: the light is directional (--light-dir), arriving from RenderParams.light_direction. */
#ifndef VR_LIGHT_DIRECTIONAL
#define VR_LIGHT_DIRECTIONAL 0
#endif

/* A trilinear density sample at p in either storage (shadow rays, the light volume). */
inline float volume_sample_trilinear(VolumeSource density, __constant RenderParams* P, float3 p) {
#if VR_MODE_STORAGE == VR_STORAGE_BRICKS
  return brick_sample_trilinear(density, P, p);
#else
  return vol_sample_trilinear(density, &P->volume, p);
#endif
}

/* The density integral towards the light, divided by the step: the sum of the shadow samples'
 * densities at p + j*step*L (p: the sample clamped into the clipped box), j = 1, 2, ... while
 * inside the (clipped) box and before a point light (a directional one, VR_LIGHT_DIRECTIONAL,
 * lies beyond the box), and until the sum exceeds P->shadow_sum_limit (VR_SHADOW_DEPTH_CUTOFF). */
inline float shadow_density_sum(VolumeSource density, __constant RenderParams* P, float3 sample, uint* samples) {
  /* From the sample clamped into the box: a sample on a face (the first one of a ray entering
   * there) may lie a rounding error outside it, which would leave a shadow ray parallel to that
   * face unshadowed or not by chance. */
  const float3 p = clamp(sample, P->clip_min.xyz, P->clip_max.xyz);
#if VR_LIGHT_DIRECTIONAL
  const float3 L = P->light_direction.xyz;
  const float dist = INFINITY;
#else
  const float3 to_light = P->light_position.xyz - p;
  const float dist = length(to_light);
  if (dist <= 0.0f) return 0.0f;
  const float3 L = to_light / dist;
#endif
  float t_near, t_far;
  if (!ray_box_intersect(p, L, P->clip_min.xyz, P->clip_max.xyz, &t_near, &t_far)) return 0.0f;
  const float step = P->shadow_dt;
  /* Integer trip count: sample j is taken iff j*step <= min(t_far, dist). */
  const int count = (int)floor(fmin(t_far, dist) / step);
  const float limit = P->shadow_sum_limit;
  float sum = 0.0f;
  int j = 1;
  for (; j <= count && !(sum > limit); ++j) sum += volume_sample_trilinear(density, P, p + ((float)j * step) * L);
  *samples += (uint)(j - 1);
  return sum;
}

/* Beer-Lambert transmittance from p towards the light: T = prod exp(-kappa*rho_j*step) over the
 * shadow samples, evaluated as one exp of the summed optical depth. */
inline float shadow_transmittance(VolumeSource density, __constant RenderParams* P, float3 p, uint* samples) {
  return exp(-P->kappa * P->shadow_dt * shadow_density_sum(density, P, p, samples));
}

