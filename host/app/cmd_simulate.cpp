// `volrender simulate`: the smoke solver (host/scene/smoke_model.h) on the device or the reference, its
// density every K steps as numbered gzip NRRD files (NAME_0000.nrrd ...) with the parameters in
// each header, progress on stderr and the step time on stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <vector>

#include <unistd.h>

#include "app/commands.h"
#include "app/options.h"
#include "reference/smoke_solver.h"
#include "sim/smoke_solver.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "volume/header_io.h"
#include "volume/write.h"

namespace vr::app {
namespace {

struct SimulateOptions {
  DeviceOptions device;
  sim::SmokeParams params;
  std::vector<int> dims{96, 144, 96};
  int steps = 135;  // the default scene's frame (data/README.md)
  int every = 0;  // 0: only the last step
  std::string out;
  std::string dtype = "float32";
};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);  // floats: 7 digits give 0.08, not 0.0799999982
  return buf;
}

// The stored density grid of one frame: float32 as computed, or quantised to the full range of
// uint16/uint8 (0 -> 0, 1 -> the type's maximum, rounded to nearest).
StoredGrid frame_grid(const std::string& name, const std::vector<float>& density, glm::ivec3 dims, DType dtype) {
  StoredGrid g;
  g.name = name;
  g.format = "nrrd";
  g.dtype = dtype;
  g.dims = dims;
  g.spacing = glm::dvec3(1.0);  // cells
  g.origin = glm::dvec3(0.5);   // the first cell's centre
  g.bytes.resize(density.size() * dtype_size(dtype));
  for (size_t i = 0; i < density.size(); ++i) {
    const float d = density[i];
    if (dtype == DType::float32) g.set<float>(i, d);
    else if (dtype == DType::uint16) g.set<uint16_t>(i, uint16_t(std::lround(double(d) * 65535.0)));
    else g.set<uint8_t>(i, uint8_t(std::lround(double(d) * 255.0)));
  }
  return g;
}

void check(bool ok, const std::string& message) {
  if (!ok) throw InputError(message);
}

void run_simulate(SimulateOptions& o) {
  sim::SmokeParams& p = o.params;
  check(o.dims.size() == 3, "--dims takes X,Y,Z");
  for (int a = 0; a < 3; ++a) check(o.dims[size_t(a)] >= 2 && o.dims[size_t(a)] <= 1024, "--dims: every axis must be 2..1024 cells");
  p.dims = glm::ivec3(o.dims[0], o.dims[1], o.dims[2]);
  const int every = o.every == 0 ? o.steps : o.every;
  check(o.steps % every == 0, "--steps " + std::to_string(o.steps) + " is not a multiple of --every " + std::to_string(every));
  check(std::isfinite(p.dt) && p.dt > 0 && p.dt <= 100, "--dt must be in (0, 100]");
  for (const auto& [name, value] : {std::pair<const char*, float>{"--alpha", p.alpha}, {"--beta", p.beta}, {"--ambient", p.ambient},
                                    {"--vorticity", p.vorticity}, {"--emit-inflow", p.emit_inflow},
                                    {"--emit-temperature", p.emit_temperature}})
    check(std::isfinite(value) && std::fabs(value) <= 1e6f, std::string(name) + " must be a finite number of magnitude at most 1e6");
  check(std::isfinite(p.sor) && p.sor > 0 && p.sor < 2, "--sor must be in (0, 2) (over-relaxation converges only there)");
  check(std::isfinite(p.emit_radius) && p.emit_radius > 0, "--emit-radius must be positive");
  check(std::isfinite(p.emit_height) && p.emit_height > 0 && p.emit_height <= float(p.dims.y), "--emit-height must be in (0, ny]");
  check(std::isfinite(p.emit_noise) && p.emit_noise >= 0 && p.emit_noise <= 2, "--emit-noise must be in [0, 2]");
  const std::string ext = o.out.size() > 5 ? io::lower(o.out.substr(o.out.size() - 5)) : "";
  check(ext == ".nrrd", o.out + ": simulate writes gzip NRRD: the output must end in .nrrd");
  // An output folder that cannot be written fails now, not after the first frame's steps.
  const std::string dir = io::directory_of(o.out);
  check(::access(dir.empty() ? "." : dir.c_str(), W_OK) == 0, o.out + ": cannot write into the folder '" + (dir.empty() ? "." : dir) + "'");
  const DType dtype = *parse_dtype(o.dtype);

  const bool on_device = !o.device.reference();
  std::unique_ptr<cl::Context> ctx;
  std::unique_ptr<sim::SmokeSolver> solver;
  sim::SmokeState state;
  std::string where = "reference (scalar C++, 1 thread)";
  if (on_device) {
    ctx = std::make_unique<cl::Context>(o.device.select());
    solver = std::make_unique<sim::SmokeSolver>(*ctx, p);
    where = ctx->device().name + " (" + ctx->device().platform_name + ")";
  } else {
    state = sim::empty_state(p);
  }
  install_interrupt_handler();

  const NrrdKeyValues fixed = {
      {"volrender_simulate", std::string("volrender ") + VOLRENDER_VERSION + " simulate, " +
                                 (on_device ? "opencl" : "reference") + " backend"},
      {"grid", std::to_string(p.dims.x) + " " + std::to_string(p.dims.y) + " " + std::to_string(p.dims.z) +
                   " cells (MAC grid, cell size 1)"},
      {"dt", number(p.dt)}, {"alpha", number(p.alpha)}, {"beta", number(p.beta)}, {"ambient", number(p.ambient)},
      {"vorticity", number(p.vorticity)}, {"pressure_iterations", std::to_string(p.pressure_iterations) + " red-black SOR"},
      {"sor", number(p.sor)}, {"emit_radius", number(p.emit_radius)}, {"emit_height", number(p.emit_height)},
      {"emit_inflow", number(p.emit_inflow)}, {"emit_temperature", number(p.emit_temperature)},
      {"emit_noise", number(p.emit_noise)}, {"steps", std::to_string(o.steps)}, {"every", std::to_string(every)},
      {"density", dtype == DType::float32 ? "as stored, 0..1" : std::string("stored / ") + (dtype == DType::uint16 ? "65535" : "255")},
  };
  using clock = std::chrono::steady_clock;
  double step_seconds = 0;
  const int frames = o.steps / every;
  // The five parts of a step one by one (the order of SmokeSolver::step and reference::smoke::step),
  // each timed to its end (the device's queue finished), so the step time splits by part.
  struct Part {
    const char* name;
    std::function<void(int step)> run;
  };
  namespace smoke = reference::smoke;
  const std::vector<Part> parts =
      solver ? std::vector<Part>{{"emit", [&](int s) { solver->emit(s); }},
                                 {"forces", [&](int) { solver->add_forces(); }},
                                 {"advect_velocity", [&](int) { solver->advect_velocity(); }},
                                 {"project", [&](int) { solver->project(); }},
                                 {"advect_scalars", [&](int) { solver->advect_scalars(); }}}
             : std::vector<Part>{{"emit", [&](int s) { smoke::emit(state, p, s); }},
                                 {"forces", [&](int) { smoke::add_forces(state, p); }},
                                 {"advect_velocity", [&](int) { smoke::advect_velocity(state, p); }},
                                 {"project", [&](int) { smoke::project(state, p); }},
                                 {"advect_scalars", [&](int) { smoke::advect_scalars(state, p); }}};
  std::vector<double> part_seconds(parts.size(), 0.0);
  for (int s = 0; s < o.steps; ++s) {
    throw_if_interrupted();
    for (size_t part = 0; part < parts.size(); ++part) {
      const auto t0 = clock::now();
      parts[part].run(s);
      if (solver) solver->finish();
      const double seconds = std::chrono::duration<double>(clock::now() - t0).count();
      part_seconds[part] += seconds;
      step_seconds += seconds;
    }
    if ((s + 1) % every == 0) {
      const int f = (s + 1) / every - 1;
      const std::string path = frame_path(o.out, f);
      NrrdKeyValues keys = fixed;
      keys.push_back({"step", std::to_string(s + 1)});
      keys.push_back({"time", number(double(s + 1) * double(p.dt))});
      const std::vector<float> density = solver ? solver->download_density() : state.density;
      write_nrrd(path, frame_grid(path, density, p.dims, dtype), true, keys);
    }
    const int width = 40, done = (s + 1) * width / o.steps;
    std::fprintf(stderr, "\rsimulate [%s%s] step %d/%d", std::string(size_t(done), '#').c_str(),
                 std::string(size_t(width - done), '.').c_str(), s + 1, o.steps);
  }
  std::fprintf(stderr, "\n");
  const double per_step = step_seconds / o.steps;
  std::printf("wrote %d frame%s: %s .. %s\n", frames, frames == 1 ? "" : "s", frame_path(o.out, 0).c_str(),
              frame_path(o.out, frames - 1).c_str());
  std::printf("grid: %dx%dx%d cells, %d steps, dt %s, %d pressure sweeps a step\n", p.dims.x, p.dims.y, p.dims.z, o.steps,
              number(p.dt).c_str(), p.pressure_iterations);
  std::printf("backend: %s\n", where.c_str());
  // The last projection's residual: what is left of the divergence it drives to 0.
  const sim::SmokeState last = solver ? solver->download() : std::move(state);
  float max_div = 0;
  for (float d : reference::smoke::divergence(last, p)) max_div = std::max(max_div, std::fabs(d));
  std::printf("max_divergence: %.3g (after the last projection)\n", double(max_div));
  std::printf("step_ms: %.2f\ncells_per_second: %.4g\nsimulation_s: %.2f\n", 1e3 * per_step,
              double(p.cells()) / per_step, step_seconds);
  std::printf("part_ms:");
  for (size_t part = 0; part < parts.size(); ++part)
    std::printf(" %s %.2f", parts[part].name, 1e3 * part_seconds[part] / o.steps);
  std::printf("\n");
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Simulate a smoke plume (Fedkiw, Stam, Jensen 2001) into numbered gzip NRRD files");
  auto o = std::make_shared<SimulateOptions>();
  sim::SmokeParams& p = o->params;
  add_device_options(*cmd, o->device);
  cmd->add_option("--out", o->out, "output NAME.nrrd: frames NAME_0000.nrrd, NAME_0001.nrrd ...")->required();
  cmd->add_option("--steps", o->steps, "time steps to simulate")->check(CLI::Range(1, 1000000))->capture_default_str();
  cmd->add_option("--every", o->every, "write a frame every K steps (default: the last step only)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--dims", o->dims, "grid X,Y,Z in cells (y up)")->delimiter(',')->expected(3)->capture_default_str();
  cmd->add_option("--dt", p.dt, "time step (cells per unit velocity)")->capture_default_str();
  cmd->add_option("--alpha", p.alpha, "buoyancy: downward force per unit density")->capture_default_str();
  cmd->add_option("--beta", p.beta, "buoyancy: upward force per unit of temperature above ambient")->capture_default_str();
  cmd->add_option("--ambient", p.ambient, "ambient temperature T_ambient")->capture_default_str();
  cmd->add_option("--vorticity", p.vorticity, "vorticity confinement epsilon")->capture_default_str();
  cmd->add_option("--pressure-iterations", p.pressure_iterations, "red-black SOR sweeps per step")
      ->check(CLI::Range(1, 100000))->capture_default_str();
  cmd->add_option("--sor", p.sor, "over-relaxation factor in (0,2)")->capture_default_str();
  cmd->add_option("--emit-radius", p.emit_radius, "emitter cylinder radius (cells)")->capture_default_str();
  cmd->add_option("--emit-height", p.emit_height, "emitter cylinder height (cells)")->capture_default_str();
  cmd->add_option("--emit-inflow", p.emit_inflow, "upward inflow velocity in the emitter")->capture_default_str();
  cmd->add_option("--emit-temperature", p.emit_temperature, "temperature in the emitter")->capture_default_str();
  cmd->add_option("--emit-noise", p.emit_noise, "relative inflow perturbation per column and step, in [0,2]")->capture_default_str();
  cmd->add_option("--dtype", o->dtype, "stored density: float32, or uint16/uint8 quantised (0..1 to the full range)")
      ->check(CLI::IsMember({"float32", "uint16", "uint8"}))->capture_default_str();
  cmd->callback([o] { run_simulate(*o); });
}

}  // namespace vr::app
