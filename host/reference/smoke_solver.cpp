// The smoke solver as plain loops over the grid, one function per step (see scene/smoke_model.h).
#include "reference/smoke_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace vr::reference::smoke {
namespace {

// A read-only view of one stored grid (cells or one face component) of size n.
struct View {
  const std::vector<float>& data;
  glm::ivec3 n;
  float at(int x, int y, int z) const { return data[size_t(x) + size_t(n.x) * (size_t(y) + size_t(n.y) * size_t(z))]; }
};

size_t flat(glm::ivec3 n, int x, int y, int z) { return size_t(x) + size_t(n.x) * (size_t(y) + size_t(n.y) * size_t(z)); }

// The lower sample index and weight along one axis of `size` samples at coordinate c (clamped).
void axis_weights(float c, int size, int& lo, int& hi, float& t) {
  const float top = float(size - 1);
  if (c < 0.0f) c = 0.0f;
  if (c > top) c = top;
  lo = int(std::floor(c));  // at most size - 1: then hi = lo and t = 0, exact on the last sample
  t = c - float(lo);
  hi = std::min(lo + 1, size - 1);
}

float mix(float a, float b, float t) { return a + t * (b - a); }  // exact for a == b

// Trilinear interpolation at index coordinates (x,y,z), clamped into the grid.
float sample(const View& g, float x, float y, float z) {
  int x0, x1, y0, y1, z0, z1;
  float tx, ty, tz;
  axis_weights(x, g.n.x, x0, x1, tx);
  axis_weights(y, g.n.y, y0, y1, ty);
  axis_weights(z, g.n.z, z0, z1, tz);
  const float front = mix(mix(g.at(x0, y0, z0), g.at(x1, y0, z0), tx), mix(g.at(x0, y1, z0), g.at(x1, y1, z0), tx), ty);
  const float back = mix(mix(g.at(x0, y0, z1), g.at(x1, y0, z1), tx), mix(g.at(x0, y1, z1), g.at(x1, y1, z1), tx), ty);
  return mix(front, back, tz);
}

struct Faces {
  View u, v, w;
  Faces(const SmokeState& s, glm::ivec3 n)
      : u{s.u, n + glm::ivec3(1, 0, 0)}, v{s.v, n + glm::ivec3(0, 1, 0)}, w{s.w, n + glm::ivec3(0, 0, 1)} {}
  // Velocity at point (x,y,z) in cell units: u is stored at (i, j+.5, k+.5), and so on.
  glm::vec3 at(glm::vec3 q) const {
    return {sample(u, q.x, q.y - 0.5f, q.z - 0.5f), sample(v, q.x - 0.5f, q.y, q.z - 0.5f),
            sample(w, q.x - 0.5f, q.y - 0.5f, q.z)};
  }
  // Midpoint rule: half a step back, then the whole step with the velocity found there.
  glm::vec3 departure(glm::vec3 q, float dt) const {
    const glm::vec3 half = q - 0.5f * dt * at(q);
    return q - dt * at(half);
  }
};

uint32_t lowbias32(uint32_t h) {
  h = (h ^ (h >> 16)) * 0x7feb352du;
  h = (h ^ (h >> 15)) * 0x846ca68bu;
  return h ^ (h >> 16);
}

}  // namespace

void emit(SmokeState& s, const SmokeParams& p, int step) {
  const glm::ivec3 n = p.dims;
  const float r2 = p.emit_radius * p.emit_radius;
  for (int z = 0; z < n.z; ++z)
    for (int x = 0; x < n.x; ++x) {
      const float ox = float(x) + 0.5f - 0.5f * float(n.x), oz = float(z) + 0.5f - 0.5f * float(n.z);
      if (ox * ox + oz * oz >= r2) continue;
      const uint32_t key = uint32_t(x) + 4096u * (uint32_t(z) + 4096u * uint32_t(step));
      const float jitter = float(lowbias32(key) >> 8) / 16777216.0f;
      const float inflow = p.emit_inflow * (1.0f + p.emit_noise * (jitter - 0.5f));
      for (int y = 0; y <= n.y && float(y) <= p.emit_height; ++y) s.v[flat(n + glm::ivec3(0, 1, 0), x, y, z)] = inflow;
      for (int y = 0; y < n.y && float(y) + 0.5f < p.emit_height; ++y) {
        s.density[flat(n, x, y, z)] = 1.0f;
        s.temperature[flat(n, x, y, z)] = p.emit_temperature;
      }
    }
}

void add_forces(SmokeState& s, const SmokeParams& p) {
  const glm::ivec3 n = p.dims;
  const glm::ivec3 nu = n + glm::ivec3(1, 0, 0), nv = n + glm::ivec3(0, 1, 0), nw = n + glm::ivec3(0, 0, 1);
  const size_t cells = p.cells();
  // Velocity at the cell centres: the mean of the two faces on each axis.
  std::vector<glm::vec3> centre(cells);
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x)
        centre[flat(n, x, y, z)] = 0.5f * glm::vec3(s.u[flat(nu, x, y, z)] + s.u[flat(nu, x + 1, y, z)],
                                                    s.v[flat(nv, x, y, z)] + s.v[flat(nv, x, y + 1, z)],
                                                    s.w[flat(nw, x, y, z)] + s.w[flat(nw, x, y, z + 1)]);
  // d/d(axis) at a cell: central difference, one-sided at the first and last cell, none on an
  // axis of one cell.
  auto derivative = [&](auto&& field, int x, int y, int z, int axis) {
    glm::ivec3 a(x, y, z), b(x, y, z);
    a[axis] = std::max(a[axis] - 1, 0);
    b[axis] = std::min(b[axis] + 1, n[axis] - 1);
    const int span = b[axis] - a[axis];
    using T = decltype(field(a));
    if (span == 0) return T(0);
    return (field(b) - field(a)) / float(span);
  };
  auto velocity = [&](glm::ivec3 c) { return centre[flat(n, c.x, c.y, c.z)]; };
  std::vector<glm::vec3> omega(cells);
  std::vector<float> omega_norm(cells);
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        const glm::vec3 dx = derivative(velocity, x, y, z, 0), dy = derivative(velocity, x, y, z, 1),
                        dz = derivative(velocity, x, y, z, 2);
        const glm::vec3 o(dy.z - dz.y, dz.x - dx.z, dx.y - dy.x);
        omega[flat(n, x, y, z)] = o;
        omega_norm[flat(n, x, y, z)] = std::sqrt(o.x * o.x + o.y * o.y + o.z * o.z);
      }
  auto norm_at = [&](glm::ivec3 c) { return omega_norm[flat(n, c.x, c.y, c.z)]; };
  std::vector<glm::vec3> force(cells);
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        const glm::vec3 eta(derivative(norm_at, x, y, z, 0), derivative(norm_at, x, y, z, 1), derivative(norm_at, x, y, z, 2));
        const float length = std::sqrt(eta.x * eta.x + eta.y * eta.y + eta.z * eta.z);
        const size_t c = flat(n, x, y, z);
        glm::vec3 f(0.0f);
        if (length > 1e-12f) f = p.vorticity * glm::cross(eta / length, omega[c]);
        f.y += p.beta * (s.temperature[c] - p.ambient) - p.alpha * s.density[c];
        force[c] = f;
      }
  auto f_at = [&](int x, int y, int z) { return force[flat(n, x, y, z)]; };
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y) {
      s.u[flat(nu, 0, y, z)] = 0.0f;
      s.u[flat(nu, n.x, y, z)] = 0.0f;
      for (int x = 1; x < n.x; ++x) s.u[flat(nu, x, y, z)] += p.dt * 0.5f * (f_at(x - 1, y, z).x + f_at(x, y, z).x);
    }
  for (int z = 0; z < n.z; ++z)
    for (int x = 0; x < n.x; ++x) {
      for (int y = 1; y < n.y; ++y) s.v[flat(nv, x, y, z)] += p.dt * 0.5f * (f_at(x, y - 1, z).y + f_at(x, y, z).y);
      s.v[flat(nv, x, n.y, z)] += p.dt * f_at(x, n.y - 1, z).y;  // the open top: its one cell
    }
  for (int y = 0; y < n.y; ++y)
    for (int x = 0; x < n.x; ++x) {
      s.w[flat(nw, x, y, 0)] = 0.0f;
      s.w[flat(nw, x, y, n.z)] = 0.0f;
      for (int z = 1; z < n.z; ++z) s.w[flat(nw, x, y, z)] += p.dt * 0.5f * (f_at(x, y, z - 1).z + f_at(x, y, z).z);
    }
}

void advect_velocity(SmokeState& s, const SmokeParams& p) {
  const glm::ivec3 n = p.dims;
  const Faces faces(s, n);
  std::vector<float> u(s.u.size(), 0.0f), v(s.v), w(s.w.size(), 0.0f);  // walls 0, bottom kept
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 1; x < n.x; ++x) {
        const glm::vec3 d = faces.departure({float(x), float(y) + 0.5f, float(z) + 0.5f}, p.dt);
        u[flat(faces.u.n, x, y, z)] = sample(faces.u, d.x, d.y - 0.5f, d.z - 0.5f);
      }
  for (int z = 0; z < n.z; ++z)
    for (int y = 1; y <= n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        const glm::vec3 d = faces.departure({float(x) + 0.5f, float(y), float(z) + 0.5f}, p.dt);
        v[flat(faces.v.n, x, y, z)] = sample(faces.v, d.x - 0.5f, d.y, d.z - 0.5f);
      }
  for (int z = 1; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        const glm::vec3 d = faces.departure({float(x) + 0.5f, float(y) + 0.5f, float(z)}, p.dt);
        w[flat(faces.w.n, x, y, z)] = sample(faces.w, d.x - 0.5f, d.y - 0.5f, d.z);
      }
  s.u.swap(u);
  s.v.swap(v);
  s.w.swap(w);
}

std::vector<float> divergence(const SmokeState& s, const SmokeParams& p) {
  const glm::ivec3 n = p.dims;
  const glm::ivec3 nu = n + glm::ivec3(1, 0, 0), nv = n + glm::ivec3(0, 1, 0), nw = n + glm::ivec3(0, 0, 1);
  std::vector<float> div(p.cells());
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x)
        div[flat(n, x, y, z)] = (s.u[flat(nu, x + 1, y, z)] - s.u[flat(nu, x, y, z)]) +
                                (s.v[flat(nv, x, y + 1, z)] - s.v[flat(nv, x, y, z)]) +
                                (s.w[flat(nw, x, y, z + 1)] - s.w[flat(nw, x, y, z)]);
  return div;
}

void project(SmokeState& s, const SmokeParams& p) {
  const glm::ivec3 n = p.dims;
  const std::vector<float> div = divergence(s, p);
  std::vector<float>& pr = s.pressure;
  auto P = [&](int x, int y, int z) -> float& { return pr[flat(n, x, y, z)]; };
  for (int sweep = 0; sweep < p.pressure_iterations; ++sweep)
    for (int parity = 0; parity < 2; ++parity)
      for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
          for (int x = (y + z + parity) % 2; x < n.x; x += 2) {
            // Neighbours across walls are absent; the open top's neighbour holds p = 0.
            float total = 0.0f;
            int neighbours = 0;
            if (x > 0) total += P(x - 1, y, z), ++neighbours;
            if (x + 1 < n.x) total += P(x + 1, y, z), ++neighbours;
            if (y > 0) total += P(x, y - 1, z), ++neighbours;
            if (y + 1 < n.y) total += P(x, y + 1, z);
            ++neighbours;
            if (z > 0) total += P(x, y, z - 1), ++neighbours;
            if (z + 1 < n.z) total += P(x, y, z + 1), ++neighbours;
            float& here = P(x, y, z);
            here += p.sor * ((total - div[flat(n, x, y, z)]) / float(neighbours) - here);
          }
  const glm::ivec3 nu = n + glm::ivec3(1, 0, 0), nv = n + glm::ivec3(0, 1, 0), nw = n + glm::ivec3(0, 0, 1);
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 1; x < n.x; ++x) s.u[flat(nu, x, y, z)] -= P(x, y, z) - P(x - 1, y, z);
  for (int z = 0; z < n.z; ++z)
    for (int y = 1; y <= n.y; ++y)
      for (int x = 0; x < n.x; ++x) s.v[flat(nv, x, y, z)] -= (y < n.y ? P(x, y, z) : 0.0f) - P(x, y - 1, z);
  for (int z = 1; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) s.w[flat(nw, x, y, z)] -= P(x, y, z) - P(x, y, z - 1);
}

void advect_scalars(SmokeState& s, const SmokeParams& p) {
  const glm::ivec3 n = p.dims;
  const Faces faces(s, n);
  const View d{s.density, n}, t{s.temperature, n};
  std::vector<float> d2(s.density.size()), t2(s.temperature.size());
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x) {
        const glm::vec3 q = faces.departure({float(x) + 0.5f, float(y) + 0.5f, float(z) + 0.5f}, p.dt) - 0.5f;
        const size_t c = flat(n, x, y, z);
        d2[c] = std::clamp(sample(d, q.x, q.y, q.z), 0.0f, 1.0f);
        t2[c] = sample(t, q.x, q.y, q.z);
      }
  s.density.swap(d2);
  s.temperature.swap(t2);
}

void step(SmokeState& s, const SmokeParams& p, int step_index) {
  emit(s, p, step_index);
  add_forces(s, p);
  advect_velocity(s, p);
  project(s, p);
  advect_scalars(s, p);
}

}  // namespace vr::reference::smoke
