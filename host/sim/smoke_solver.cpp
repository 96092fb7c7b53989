// Buffers and launches of the device smoke solver. The kernels have no work-group cooperation
// and guard their ranges, so any work-group shape is correct; its size comes from the device.
#include "sim/smoke_solver.h"

#include <algorithm>
#include <array>
#include <map>
#include <utility>

#include "cl/launch_shape.h"
#include "util/error.h"

namespace vr::sim {

struct SmokeSolver::Impl {
  const cl::Context& ctx;
  SmokeParams p;
  cl::Program program;
  cl::Kernel emit, vorticity, forces, apply_forces, advect_velocity, divergence, sweep, subtract, advect_scalars;
  cl::Buffer density, temperature, pressure, div, u, v, w, density2, temperature2, u2, v2, w2, omega, force;
  size_t cells[3], faces[3], vfaces[3], half[3];  // half: one of each pair of cells along x

  Impl(const cl::Context& c, const SmokeParams& params)
      : ctx(c),
        p(params),
        program(c, {"smoke_solver.cl"}),
        emit(program, "smoke_emit"),
        vorticity(program, "smoke_vorticity"),
        forces(program, "smoke_forces"),
        apply_forces(program, "smoke_apply_forces"),
        advect_velocity(program, "smoke_advect_velocity"),
        divergence(program, "smoke_divergence"),
        sweep(program, "smoke_pressure_sweep"),
        subtract(program, "smoke_subtract_gradient"),
        advect_scalars(program, "smoke_advect_scalars") {
    const size_t n = p.cells() * sizeof(float);
    density = cl::Buffer(c, n, CL_MEM_READ_WRITE, "smoke density");
    temperature = cl::Buffer(c, n, CL_MEM_READ_WRITE, "smoke temperature");
    pressure = cl::Buffer(c, n, CL_MEM_READ_WRITE, "smoke pressure");
    div = cl::Buffer(c, n, CL_MEM_READ_WRITE, "smoke divergence");
    density2 = cl::Buffer(c, n, CL_MEM_READ_WRITE, "smoke density");
    temperature2 = cl::Buffer(c, n, CL_MEM_READ_WRITE, "smoke temperature");
    u = cl::Buffer(c, p.u_count() * sizeof(float), CL_MEM_READ_WRITE, "smoke velocity u");
    v = cl::Buffer(c, p.v_count() * sizeof(float), CL_MEM_READ_WRITE, "smoke velocity v");
    w = cl::Buffer(c, p.w_count() * sizeof(float), CL_MEM_READ_WRITE, "smoke velocity w");
    u2 = cl::Buffer(c, p.u_count() * sizeof(float), CL_MEM_READ_WRITE, "smoke velocity u");
    v2 = cl::Buffer(c, p.v_count() * sizeof(float), CL_MEM_READ_WRITE, "smoke velocity v");
    w2 = cl::Buffer(c, p.w_count() * sizeof(float), CL_MEM_READ_WRITE, "smoke velocity w");
    omega = cl::Buffer(c, 4 * n, CL_MEM_READ_WRITE, "smoke vorticity");
    force = cl::Buffer(c, 4 * n, CL_MEM_READ_WRITE, "smoke force");
    for (int a = 0; a < 3; ++a) {
      cells[a] = size_t(p.dims[a]);
      faces[a] = size_t(p.dims[a]) + 1;
      vfaces[a] = size_t(p.dims[a]) + (a == 1 ? 1 : 0);
      half[a] = a == 0 ? (size_t(p.dims[a]) + 1) / 2 : cells[a];
    }
  }

  // Work-groups of the kernel's preferred multiple along x (the driver's SIMD width on CPUs, a
  // warp or wavefront on GPUs; at least 8) and up to 4 rows along y, cut to the kernel's and
  // device's limits by the one launch-shape rule (cl/launch_shape.h). Left to the driver
  // (nullptr), PoCL picks a divisor of the global size, often 1 for the odd face grids.
  std::map<cl_kernel, std::array<size_t, 3>> locals;
  const size_t* local_size(const cl::Kernel& k) {
    auto it = locals.find(k.get());
    if (it == locals.end()) {
      const cl::LaunchLimits limits = cl::query_launch_limits(ctx, k);
      const size_t x = std::max<size_t>(limits.preferred_multiple, 8);
      it = locals.emplace(k.get(), cl::choose_local_size(limits, {x, 4, 1})).first;
    }
    return it->second.data();
  }

  // Sets the arguments in order, then the grid sizes, then the rest.
  template <class... Rest>
  void run(cl::Kernel& k, const size_t* global, std::initializer_list<const cl::Buffer*> buffers, Rest... rest) {
    cl_uint index = 0;
    for (const cl::Buffer* b : buffers) k.set_arg(index++, *b);
    k.set_arg(index++, cl_int(p.dims.x));
    k.set_arg(index++, cl_int(p.dims.y));
    k.set_arg(index++, cl_int(p.dims.z));
    (k.set_arg(index++, rest), ...);
    k.launch(ctx, 3, global, local_size(k));
  }
};

SmokeSolver::SmokeSolver(const cl::Context& ctx, const SmokeParams& params) {
  // The kernels index with 32-bit integers.
  const glm::ivec3 d = params.dims;
  if (double(d.x + 1) * double(d.y + 1) * double(d.z + 1) * 4.0 > double(0x7fffffff))
    throw cl::DeviceLimitError("smoke grid " + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z) +
                               ": the device solver indexes at most 2^31-1 values per buffer");
  impl_ = std::make_unique<Impl>(ctx, params);
  upload(empty_state(params));
}

SmokeSolver::~SmokeSolver() = default;

const SmokeParams& SmokeSolver::params() const { return impl_->p; }

void SmokeSolver::upload(const SmokeState& s) {
  Impl& m = *impl_;
  auto put = [&](const cl::Buffer& b, const std::vector<float>& data, size_t count) {
    if (data.size() != count) throw Error(kExitInternal, "smoke state does not match the solver's grid");
    b.write(m.ctx, data.data(), count * sizeof(float));
  };
  put(m.density, s.density, m.p.cells());
  put(m.temperature, s.temperature, m.p.cells());
  put(m.pressure, s.pressure, m.p.cells());
  put(m.u, s.u, m.p.u_count());
  put(m.v, s.v, m.p.v_count());
  put(m.w, s.w, m.p.w_count());
}

SmokeState SmokeSolver::download() const {
  const Impl& m = *impl_;
  SmokeState s = empty_state(m.p);
  m.density.read(m.ctx, s.density.data(), s.density.size() * sizeof(float));
  m.temperature.read(m.ctx, s.temperature.data(), s.temperature.size() * sizeof(float));
  m.pressure.read(m.ctx, s.pressure.data(), s.pressure.size() * sizeof(float));
  m.u.read(m.ctx, s.u.data(), s.u.size() * sizeof(float));
  m.v.read(m.ctx, s.v.data(), s.v.size() * sizeof(float));
  m.w.read(m.ctx, s.w.data(), s.w.size() * sizeof(float));
  return s;
}

std::vector<float> SmokeSolver::download_density() const {
  const Impl& m = *impl_;
  std::vector<float> d(m.p.cells());
  m.density.read(m.ctx, d.data(), d.size() * sizeof(float));
  return d;
}

std::vector<float> SmokeSolver::download_temperature() const {
  const Impl& m = *impl_;
  std::vector<float> t(m.p.cells());
  m.temperature.read(m.ctx, t.data(), t.size() * sizeof(float));
  return t;
}

void SmokeSolver::emit(int step) {
  Impl& m = *impl_;
  m.run(m.emit, m.vfaces, {&m.density, &m.temperature, &m.v}, m.p.emit_radius, m.p.emit_height, m.p.emit_inflow,
        m.p.emit_temperature, m.p.emit_noise, cl_int(step));
}

void SmokeSolver::add_forces() {
  Impl& m = *impl_;
  m.run(m.vorticity, m.cells, {&m.u, &m.v, &m.w, &m.omega});
  m.run(m.forces, m.cells, {&m.omega, &m.density, &m.temperature, &m.force}, m.p.vorticity, m.p.alpha, m.p.beta,
        m.p.ambient);
  m.run(m.apply_forces, m.faces, {&m.u, &m.v, &m.w, &m.force}, m.p.dt);
}

void SmokeSolver::advect_velocity() {
  Impl& m = *impl_;
  m.run(m.advect_velocity, m.faces, {&m.u, &m.v, &m.w, &m.u2, &m.v2, &m.w2}, m.p.dt);
  std::swap(m.u, m.u2);
  std::swap(m.v, m.v2);
  std::swap(m.w, m.w2);
}

void SmokeSolver::project() {
  Impl& m = *impl_;
  m.run(m.divergence, m.cells, {&m.u, &m.v, &m.w, &m.div});
  for (int i = 0; i < m.p.pressure_iterations; ++i)
    for (cl_int colour = 0; colour < 2; ++colour) m.run(m.sweep, m.half, {&m.pressure, &m.div}, colour, m.p.sor);
  m.run(m.subtract, m.faces, {&m.u, &m.v, &m.w, &m.pressure});
}

void SmokeSolver::advect_scalars() {
  Impl& m = *impl_;
  m.run(m.advect_scalars, m.cells, {&m.u, &m.v, &m.w, &m.density, &m.temperature, &m.density2, &m.temperature2}, m.p.dt);
  std::swap(m.density, m.density2);
  std::swap(m.temperature, m.temperature2);
}

void SmokeSolver::step(int step_index) {
  emit(step_index);
  add_forces();
  advect_velocity();
  project();
  advect_scalars();
}

void SmokeSolver::finish() const { impl_->ctx.finish(); }

}  // namespace vr::sim
