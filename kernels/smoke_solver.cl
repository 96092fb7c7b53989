// Smoke solver kernels (Fedkiw, Stam, Jensen 2001) on a MAC grid: grid layout, units, boundaries
// and the order of a step are documented in host/scene/smoke_model.h; host/sim/smoke_solver.cpp
// launches these, host/reference/smoke_solver.cpp computes the same steps on the host. Every
// kernel writes only its own work-item's outputs (no atomics, no reductions), so a run is the
// same bytes every time.
//
// Face grids: u has (nx+1) x ny x nz values, v nx x (ny+1) x nz, w nx x ny x (nz+1). Kernels over
// "all faces" run on (nx+1) x (ny+1) x (nz+1) work-items and each handles the components whose
// grid holds its index.

inline int cell_at(int i, int j, int k, int nx, int ny) { return i + nx * (j + ny * k); }

// Linear interpolation in the a + t (b - a) form: exact when a == b, so a constant field stays
// constant under advection whatever the weights.
inline float lerp1(float a, float b, float t) { return a + t * (b - a); }

// Trilinear sample of a gx x gy x gz grid at index coordinates q, clamped into the grid.
float sample_grid(__global const float* f, int gx, int gy, int gz, float3 q) {
  const float3 hi = (float3)((float)(gx - 1), (float)(gy - 1), (float)(gz - 1));
  q = clamp(q, (float3)(0.0f), hi);
  // On the last sample c0 = c1 and t = 0, so a sample point is returned exactly there too.
  const int3 c0 = convert_int3_rtz(q);
  const float3 t = q - convert_float3(c0);
  const int3 c1 = min(c0 + (int3)(1), (int3)(gx - 1, gy - 1, gz - 1));
  const int row = gx, slab = gx * gy;
  const int b00 = c0.y * row + c0.z * slab, b10 = c1.y * row + c0.z * slab;
  const int b01 = c0.y * row + c1.z * slab, b11 = c1.y * row + c1.z * slab;
  const float x00 = lerp1(f[b00 + c0.x], f[b00 + c1.x], t.x);
  const float x10 = lerp1(f[b10 + c0.x], f[b10 + c1.x], t.x);
  const float x01 = lerp1(f[b01 + c0.x], f[b01 + c1.x], t.x);
  const float x11 = lerp1(f[b11 + c0.x], f[b11 + c1.x], t.x);
  return lerp1(lerp1(x00, x10, t.y), lerp1(x01, x11, t.y), t.z);
}

// The velocity at a point p (cell units, cell (i,j,k) spans [i, i+1] x ...): each component from
// its own face grid.
float3 velocity_at(__global const float* u, __global const float* v, __global const float* w, int nx, int ny, int nz,
                   float3 p) {
  return (float3)(sample_grid(u, nx + 1, ny, nz, p - (float3)(0.0f, 0.5f, 0.5f)),
                  sample_grid(v, nx, ny + 1, nz, p - (float3)(0.5f, 0.0f, 0.5f)),
                  sample_grid(w, nx, ny, nz + 1, p - (float3)(0.5f, 0.5f, 0.0f)));
}

// Semi-Lagrangian back-trace with the midpoint rule: where the fluid at p was dt ago.
float3 trace_back(__global const float* u, __global const float* v, __global const float* w, int nx, int ny, int nz,
                  float3 p, float dt) {
  const float3 mid = p - (0.5f * dt) * velocity_at(u, v, w, nx, ny, nz, p);
  return p - dt * velocity_at(u, v, w, nx, ny, nz, mid);
}

// Wellons' "lowbias32" integer hash; its top 24 bits as a float in [0,1) are exact.
inline float hash01(uint x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return (float)(x >> 8) * (1.0f / 16777216.0f);
}

// Emitter: cells whose centre lies in the cylinder get d = 1 and T = temperature; v faces in it
// (the bottom face under it included) get the inflow, perturbed per column and step by
// +-noise/2 so the plume does not stay symmetric. One work-item per v face (nx x (ny+1) x nz);
// those with j < ny also own cell (i,j,k).
__kernel void smoke_emit(__global float* density, __global float* temperature, __global float* v, int nx, int ny, int nz,
                         float radius, float height, float inflow, float temp, float noise, int step) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (i >= nx || j > ny || k >= nz) return;
  const float dx = (float)i + 0.5f - 0.5f * (float)nx, dz = (float)k + 0.5f - 0.5f * (float)nz;
  if (dx * dx + dz * dz >= radius * radius) return;
  if ((float)j <= height) {
    const uint key = (uint)i + 4096u * ((uint)k + 4096u * (uint)step);
    v[i + nx * (j + (ny + 1) * k)] = inflow * (1.0f + noise * (hash01(key) - 0.5f));
  }
  if (j < ny && (float)j + 0.5f < height) {
    const int c = cell_at(i, j, k, nx, ny);
    density[c] = 1.0f;
    temperature[c] = temp;
  }
}

// Cell-centred velocity (the mean of the two faces per axis), with the cell index clamped.
float3 centre_velocity(__global const float* u, __global const float* v, __global const float* w, int nx, int ny, int nz,
                       int i, int j, int k) {
  i = clamp(i, 0, nx - 1);
  j = clamp(j, 0, ny - 1);
  k = clamp(k, 0, nz - 1);
  const int iu = i + (nx + 1) * (j + ny * k);
  const int iv = i + nx * (j + (ny + 1) * k);
  const int iw = i + nx * (j + ny * k);
  return 0.5f * (float3)(u[iu] + u[iu + 1], v[iv] + v[iv + nx], w[iw] + w[iw + nx * ny]);
}

// Vorticity omega = curl of the centred velocity (central differences, one-sided at the walls):
// xyz = omega, w = |omega|.
__kernel void smoke_vorticity(__global const float* u, __global const float* v, __global const float* w,
                              __global float4* omega, int nx, int ny, int nz) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (i >= nx || j >= ny || k >= nz) return;
  const int ip = min(i + 1, nx - 1), im = max(i - 1, 0);
  const int jp = min(j + 1, ny - 1), jm = max(j - 1, 0);
  const int kp = min(k + 1, nz - 1), km = max(k - 1, 0);
  // d/dx etc. of the centred velocity; an axis of one cell has no derivative.
  const float3 ddx = ip > im ? (centre_velocity(u, v, w, nx, ny, nz, ip, j, k) - centre_velocity(u, v, w, nx, ny, nz, im, j, k)) / (float)(ip - im) : (float3)(0.0f);
  const float3 ddy = jp > jm ? (centre_velocity(u, v, w, nx, ny, nz, i, jp, k) - centre_velocity(u, v, w, nx, ny, nz, i, jm, k)) / (float)(jp - jm) : (float3)(0.0f);
  const float3 ddz = kp > km ? (centre_velocity(u, v, w, nx, ny, nz, i, j, kp) - centre_velocity(u, v, w, nx, ny, nz, i, j, km)) / (float)(kp - km) : (float3)(0.0f);
  const float3 curl = (float3)(ddy.z - ddz.y, ddz.x - ddx.z, ddx.y - ddy.x);
  omega[cell_at(i, j, k, nx, ny)] = (float4)(curl, sqrt(dot(curl, curl)));
}

// Body force at the centre: vorticity confinement epsilon (N x omega), N = grad|omega| normalised
// (none where that gradient vanishes), plus buoyancy -alpha d + beta (T - T_ambient) along +y.
__kernel void smoke_forces(__global const float4* omega, __global const float* density, __global const float* temperature,
                           __global float4* force, int nx, int ny, int nz, float epsilon, float alpha, float beta,
                           float ambient) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (i >= nx || j >= ny || k >= nz) return;
  const int ip = min(i + 1, nx - 1), im = max(i - 1, 0);
  const int jp = min(j + 1, ny - 1), jm = max(j - 1, 0);
  const int kp = min(k + 1, nz - 1), km = max(k - 1, 0);
  float3 eta = (float3)(0.0f);
  if (ip > im) eta.x = (omega[cell_at(ip, j, k, nx, ny)].w - omega[cell_at(im, j, k, nx, ny)].w) / (float)(ip - im);
  if (jp > jm) eta.y = (omega[cell_at(i, jp, k, nx, ny)].w - omega[cell_at(i, jm, k, nx, ny)].w) / (float)(jp - jm);
  if (kp > km) eta.z = (omega[cell_at(i, j, kp, nx, ny)].w - omega[cell_at(i, j, km, nx, ny)].w) / (float)(kp - km);
  const int c = cell_at(i, j, k, nx, ny);
  const float len = sqrt(dot(eta, eta));
  float3 f = (float3)(0.0f);
  if (len > 1e-12f) f = epsilon * cross(eta / len, omega[c].xyz);
  f.y += beta * (temperature[c] - ambient) - alpha * density[c];
  force[c] = (float4)(f, 0.0f);
}

// v += dt * force on the interior faces (the mean of the two cells beside each face; the open
// top face takes its one cell's). Wall faces are set to 0; the bottom faces keep the emitter's.
__kernel void smoke_apply_forces(__global float* u, __global float* v, __global float* w, __global const float4* force,
                                 int nx, int ny, int nz, float dt) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (j < ny && k < nz) {  // u face (i, j, k), i = 0..nx
    const int f = i + (nx + 1) * (j + ny * k);
    if (i == 0 || i == nx) u[f] = 0.0f;
    else if (i < nx) u[f] += dt * 0.5f * (force[cell_at(i - 1, j, k, nx, ny)].x + force[cell_at(i, j, k, nx, ny)].x);
  }
  if (i < nx && k < nz && j > 0 && j <= ny) {  // v face (i, j, k), j = 1..ny
    const int f = i + nx * (j + (ny + 1) * k);
    const float below = force[cell_at(i, j - 1, k, nx, ny)].y;
    v[f] += j == ny ? dt * below : dt * 0.5f * (below + force[cell_at(i, j, k, nx, ny)].y);
  }
  if (i < nx && j < ny) {  // w face (i, j, k), k = 0..nz
    const int f = i + nx * (j + ny * k);
    if (k == 0 || k == nz) w[f] = 0.0f;
    else if (k < nz) w[f] += dt * 0.5f * (force[cell_at(i, j, k - 1, nx, ny)].z + force[cell_at(i, j, k, nx, ny)].z);
  }
}

// Self-advection of the face velocities into u2, v2, w2. Wall faces are 0, the bottom faces are
// copied (the emitter's inflow), every other face (the open top's too) is traced back from its
// own position.
__kernel void smoke_advect_velocity(__global const float* u, __global const float* v, __global const float* w,
                                    __global float* u2, __global float* v2, __global float* w2, int nx, int ny, int nz,
                                    float dt) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (j < ny && k < nz) {
    const int f = i + (nx + 1) * (j + ny * k);
    float value = 0.0f;
    if (i > 0 && i < nx) {
      const float3 src = trace_back(u, v, w, nx, ny, nz, (float3)((float)i, (float)j + 0.5f, (float)k + 0.5f), dt);
      value = sample_grid(u, nx + 1, ny, nz, src - (float3)(0.0f, 0.5f, 0.5f));
    }
    if (i <= nx) u2[f] = value;
  }
  if (i < nx && j <= ny && k < nz) {
    const int f = i + nx * (j + (ny + 1) * k);
    if (j == 0) {
      v2[f] = v[f];
    } else {
      const float3 src = trace_back(u, v, w, nx, ny, nz, (float3)((float)i + 0.5f, (float)j, (float)k + 0.5f), dt);
      v2[f] = sample_grid(v, nx, ny + 1, nz, src - (float3)(0.5f, 0.0f, 0.5f));
    }
  }
  if (i < nx && j < ny) {
    const int f = i + nx * (j + ny * k);
    float value = 0.0f;
    if (k > 0 && k < nz) {
      const float3 src = trace_back(u, v, w, nx, ny, nz, (float3)((float)i + 0.5f, (float)j + 0.5f, (float)k), dt);
      value = sample_grid(w, nx, ny, nz + 1, src - (float3)(0.5f, 0.5f, 0.0f));
    }
    if (k <= nz) w2[f] = value;
  }
}

// div = the net outflow of each cell through its six faces.
__kernel void smoke_divergence(__global const float* u, __global const float* v, __global const float* w,
                               __global float* divergence, int nx, int ny, int nz) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (i >= nx || j >= ny || k >= nz) return;
  const int iu = i + (nx + 1) * (j + ny * k), iv = i + nx * (j + (ny + 1) * k), iw = i + nx * (j + ny * k);
  divergence[cell_at(i, j, k, nx, ny)] = (u[iu + 1] - u[iu]) + (v[iv + nx] - v[iv]) + (w[iw + nx * ny] - w[iw]);
}

// One half-sweep of red-black SOR on sum_n (p_n - p) = div: the cells with (i+j+k) % 2 == colour
// move towards (sum_n p_n - div) / count by the factor omega. Neighbours across a wall do not
// count; the one above the top row counts with p = 0. The cells of one colour read only the
// other colour, so the order of work-items does not matter. Work-item x covers the colour's
// cell of the pair 2x, 2x+1 in its row (a global size of ceil(nx/2) along x).
__kernel void smoke_pressure_sweep(__global float* pressure, __global const float* divergence, int nx, int ny, int nz,
                                   int colour, float omega) {
  const int j = get_global_id(1), k = get_global_id(2);
  const int i = 2 * (int)get_global_id(0) + ((j + k + colour) & 1);
  if (i >= nx || j >= ny || k >= nz) return;
  const int c = cell_at(i, j, k, nx, ny);
  float sum = 0.0f;
  int count = 0;
  if (i > 0) { sum += pressure[c - 1]; ++count; }
  if (i < nx - 1) { sum += pressure[c + 1]; ++count; }
  if (j > 0) { sum += pressure[c - nx]; ++count; }
  ++count;  // above: the next row, or the open top's p = 0
  if (j < ny - 1) sum += pressure[c + nx];
  if (k > 0) { sum += pressure[c - nx * ny]; ++count; }
  if (k < nz - 1) { sum += pressure[c + nx * ny]; ++count; }
  const float target = (sum - divergence[c]) / (float)count;
  pressure[c] += omega * (target - pressure[c]);
}

// u -= grad p on every face that is not a wall or the bottom (the top face sees p = 0 above).
__kernel void smoke_subtract_gradient(__global float* u, __global float* v, __global float* w,
                                      __global const float* pressure, int nx, int ny, int nz) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (j < ny && k < nz && i > 0 && i < nx)
    u[i + (nx + 1) * (j + ny * k)] -= pressure[cell_at(i, j, k, nx, ny)] - pressure[cell_at(i - 1, j, k, nx, ny)];
  if (i < nx && k < nz && j > 0 && j <= ny) {
    const float above = j < ny ? pressure[cell_at(i, j, k, nx, ny)] : 0.0f;
    v[i + nx * (j + (ny + 1) * k)] -= above - pressure[cell_at(i, j - 1, k, nx, ny)];
  }
  if (i < nx && j < ny && k > 0 && k < nz)
    w[i + nx * (j + ny * k)] -= pressure[cell_at(i, j, k, nx, ny)] - pressure[cell_at(i, j, k - 1, nx, ny)];
}

// Density and temperature traced back from each cell centre; density clamped to [0,1].
__kernel void smoke_advect_scalars(__global const float* u, __global const float* v, __global const float* w,
                                   __global const float* density, __global const float* temperature,
                                   __global float* density2, __global float* temperature2, int nx, int ny, int nz,
                                   float dt) {
  const int i = get_global_id(0), j = get_global_id(1), k = get_global_id(2);
  if (i >= nx || j >= ny || k >= nz) return;
  const float3 p = (float3)((float)i + 0.5f, (float)j + 0.5f, (float)k + 0.5f);
  const float3 q = trace_back(u, v, w, nx, ny, nz, p, dt) - (float3)(0.5f);
  const int c = cell_at(i, j, k, nx, ny);
  density2[c] = clamp(sample_grid(density, nx, ny, nz, q), 0.0f, 1.0f);
  temperature2[c] = sample_grid(temperature, nx, ny, nz, q);
}
