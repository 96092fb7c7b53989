// Scalar reference of the smoke solver (host/scene/smoke_model.h documents the model, grid and
// order of a step). Written independently of kernels/smoke_solver.cl: the two share the state's
// layout only. Each function is one step of the device solver (host/sim/smoke_solver.h) under the
// same name, so tests compare them step by step.
#pragma once
#include "scene/smoke_model.h"

namespace vr::reference::smoke {

using sim::SmokeParams;
using sim::SmokeState;

// d = 1, T and the (perturbed) inflow in the emitter cylinder; `step` seeds the perturbation.
void emit(SmokeState& s, const SmokeParams& p, int step);
// Buoyancy and vorticity confinement, dt of them added to the faces; wall faces set to 0.
void add_forces(SmokeState& s, const SmokeParams& p);
// Semi-Lagrangian self-advection of the face velocities.
void advect_velocity(SmokeState& s, const SmokeParams& p);
// Red-black SOR (p.pressure_iterations sweeps from s.pressure), then u -= grad p.
void project(SmokeState& s, const SmokeParams& p);
// Density (clamped to [0,1]) and temperature carried by the velocity.
void advect_scalars(SmokeState& s, const SmokeParams& p);
// emit, add_forces, advect_velocity, project, advect_scalars.
void step(SmokeState& s, const SmokeParams& p, int step_index);

// Net outflow of every cell (the quantity the projection drives to 0).
std::vector<float> divergence(const SmokeState& s, const SmokeParams& p);

}  // namespace vr::reference::smoke
