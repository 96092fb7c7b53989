// The smoke solver on an OpenCL device (kernels/smoke_solver.cl; the model in
// scene/smoke_model.h). Each public step has the scalar reference's name and meaning
// (host/reference/smoke_solver.h), so tests run them one by one on both. Fixed iteration counts
// and no atomics: one device gives the same bytes every run.
#pragma once
#include <memory>

#include "cl/runtime.h"
#include "scene/smoke_model.h"

namespace vr::sim {

class SmokeSolver {
 public:
  // Compiles the kernels and allocates the grids (DeviceLimitError if they do not fit).
  SmokeSolver(const cl::Context& ctx, const SmokeParams& params);
  ~SmokeSolver();
  SmokeSolver(const SmokeSolver&) = delete;
  SmokeSolver& operator=(const SmokeSolver&) = delete;

  const SmokeParams& params() const;
  void upload(const SmokeState& state);
  SmokeState download() const;
  std::vector<float> download_density() const;
  std::vector<float> download_temperature() const;  // simulate's second channel

  void emit(int step);
  void add_forces();
  void advect_velocity();
  void project();
  void advect_scalars();
  void step(int step_index);  // all five, in that order
  void finish() const;        // waits for the queue

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vr::sim
