// The smoke simulation's model, parameters and state, shared by the device solver
// (host/sim/smoke_solver.*, kernels/smoke_solver.cl) and the scalar reference
// (host/reference/smoke_solver.*). Plain data only: no step of the solver is computed here. It
// lives in scene/, the layer both see without OpenCL, as the volumes a simulation makes do.
//
// Model (Fedkiw, Stam, Jensen, "Visual Simulation of Smoke", SIGGRAPH 2001): inviscid,
// incompressible flow carrying density d and temperature T. Units: lengths in cells (h = 1), time
// in steps of `dt`, so velocities are cells per time unit.
//
// Grid: a MAC (staggered) grid of nx x ny x nz cells, y up. Cell (i,j,k) has its centre at
// (i+0.5, j+0.5, k+0.5); d, T and the pressure p live at centres; u at the x faces (i, j+.5, k+.5),
// i = 0..nx; v at the y faces, j = 0..ny; w at the z faces, k = 0..nz. Storage is x fastest.
//
// Boundaries: the sides (x, z) and the bottom are closed walls (normal face velocity 0; inside
// the emitter disc the bottom face carries the inflow), the top is open (pressure 0 just above it,
// so smoke and air leave freely). Samples outside the grid clamp to the nearest stored value.
//
// One step, in order: emit (d = 1, T = emit_temperature, v = inflow in the emitter cylinder and on
// its bottom faces); add forces (buoyancy f_y = -alpha d + beta (T - T_ambient) and vorticity
// confinement f = epsilon h (N x omega), N = grad|omega| / |grad|omega||, both at centres, averaged
// onto faces); advect velocity (semi-Lagrangian, midpoint back-trace, trilinear); project
// (red-black SOR on the 7-point Poisson equation, a fixed number of iterations from the last step's
// pressure, then u -= grad p); advect d and T with the projected velocity, d clamped to [0,1].
#pragma once
#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

namespace vr::sim {

struct SmokeParams {
  glm::ivec3 dims{96, 144, 96};
  float dt = 1.0f;
  float alpha = 0.08f;   // buoyancy per unit density (downwards: smoke is heavy)
  float beta = 0.2f;     // buoyancy per unit temperature above ambient (upwards)
  float ambient = 0.0f;  // T_ambient
  float vorticity = 0.35f;  // confinement epsilon
  int pressure_iterations = 40;  // red-black SOR sweeps per step (each: red cells, then black)
  float sor = 1.8f;              // over-relaxation factor omega in (0, 2)
  // The emitter: a vertical cylinder standing on the bottom, centred in x and z.
  float emit_radius = 12.0f;      // cells
  float emit_height = 12.0f;      // cells
  float emit_inflow = 2.0f;       // v inside it and through the bottom face under it
  float emit_temperature = 1.0f;  // T inside it
  // The inflow varies by +-emit_noise/2 of itself per column and step (a hash of both), so the
  // symmetric set-up breaks into the eddies of a real plume.
  float emit_noise = 0.3f;

  size_t cells() const { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z); }
  size_t u_count() const { return size_t(dims.x + 1) * size_t(dims.y) * size_t(dims.z); }
  size_t v_count() const { return size_t(dims.x) * size_t(dims.y + 1) * size_t(dims.z); }
  size_t w_count() const { return size_t(dims.x) * size_t(dims.y) * size_t(dims.z + 1); }
};

// The whole state of the simulation between steps (the pressure is kept: each projection starts
// from the last one's solution, which is close).
struct SmokeState {
  std::vector<float> density, temperature, pressure;  // cells
  std::vector<float> u, v, w;                         // faces (see above for the counts)
};

// A state of zeros (still air, no smoke) sized for p.
inline SmokeState empty_state(const SmokeParams& p) {
  SmokeState s;
  s.density.assign(p.cells(), 0.0f);
  s.temperature.assign(p.cells(), p.ambient);
  s.pressure.assign(p.cells(), 0.0f);
  s.u.assign(p.u_count(), 0.0f);
  s.v.assign(p.v_count(), 0.0f);
  s.w.assign(p.w_count(), 0.0f);
  return s;
}

}  // namespace vr::sim
