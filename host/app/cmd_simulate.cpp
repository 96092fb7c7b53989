// `volrender simulate`: the smoke solver (host/scene/smoke_model.h) on the device or the
// reference, its density and temperature every K steps (docs/media.md): as numbered gzip NRRD
// files, one per channel (NAME_0000.nrrd, NAME_temperature_0000.nrrd ...) with the parameters in
// each header, or as numbered .vdb files holding both grids (NAME_0000.vdb ...); progress on
// stderr and the step time on stdout.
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
#include "util/path.h"
#include "volume/header_io.h"
#include "volume/vdb.h"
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

// The grid and the frame interval: sets params.dims and returns the interval (--every, or
// --steps for the last step only).
int check_grid_and_steps(SimulateOptions& o) {
  check(o.dims.size() == 3, "--dims takes X,Y,Z");
  for (int a = 0; a < 3; ++a) check(o.dims[size_t(a)] >= 2 && o.dims[size_t(a)] <= 1024, "--dims: every axis must be 2..1024 cells");
  o.params.dims = glm::ivec3(o.dims[0], o.dims[1], o.dims[2]);
  const int every = o.every == 0 ? o.steps : o.every;
  check(o.steps % every == 0, "--steps " + std::to_string(o.steps) + " is not a multiple of --every " + std::to_string(every));
  return every;
}

void check_physics(const sim::SmokeParams& p) {
  check(std::isfinite(p.dt) && p.dt > 0 && p.dt <= 100, "--dt must be in (0, 100]");
  for (const auto& [name, value] : {std::pair<const char*, float>{"--alpha", p.alpha}, {"--beta", p.beta}, {"--ambient", p.ambient},
                                    {"--vorticity", p.vorticity}, {"--emit-inflow", p.emit_inflow},
                                    {"--emit-temperature", p.emit_temperature}})
    check(std::isfinite(value) && std::fabs(value) <= 1e6f, std::string(name) + " must be a finite number of magnitude at most 1e6");
  check(std::isfinite(p.sor) && p.sor > 0 && p.sor < 2, "--sor must be in (0, 2) (over-relaxation converges only there)");
  check(std::isfinite(p.emit_radius) && p.emit_radius > 0, "--emit-radius must be positive");
  check(std::isfinite(p.emit_height) && p.emit_height > 0 && p.emit_height <= float(p.dims.y), "--emit-height must be in (0, ny]");
  check(std::isfinite(p.emit_noise) && p.emit_noise >= 0 && p.emit_noise <= 2, "--emit-noise must be in [0, 2]");
}

// The second channel's frames beside the density's: NAME.nrrd -> NAME_temperature.nrrd, numbered
// like the density's (NAME_temperature_0000.nrrd).
std::string temperature_path(const std::string& out) {
  return without_extension(out) + "_temperature." + lower_extension(out);
}

bool vdb_output(const std::string& out) { return lower_extension(out) == "vdb"; }

void check_output(const std::string& out, const std::string& dtype) {
  const std::string ext = lower_extension(out);
  check(ext == "nrrd" || ext == "vdb", out + ": simulate writes gzip NRRD or OpenVDB: the output must end in .nrrd or .vdb");
  check(ext != "vdb" || dtype == "float32", out + ": a .vdb holds float grids: --dtype " + dtype + " applies to .nrrd output only");
  // An output folder that cannot be written fails now, not after the first frame's steps.
  const std::string dir = io::directory_of(out);
  check(::access(dir.empty() ? "." : dir.c_str(), W_OK) == 0, out + ": cannot write into the folder '" + (dir.empty() ? "." : dir) + "'");
}

// Refuses options out of range (InputError) before anything is computed, in the order of the
// checks above; returns the frame interval.
int validate_options(SimulateOptions& o) {
  const int every = check_grid_and_steps(o);
  check_physics(o.params);
  check_output(o.out, o.dtype);
  return every;
}

// The solver the options choose: the device's (its context and SmokeSolver) or the reference's
// state, with the five parts of a step one by one (the order of SmokeSolver::step and
// reference::smoke::step), so that each can be timed.
struct Simulation {
  std::unique_ptr<cl::Context> ctx;
  std::unique_ptr<sim::SmokeSolver> solver;  // null for the reference
  sim::SmokeState state;                     // the reference's
  std::string where = "reference (scalar C++, 1 thread)";
  struct Part {
    const char* name;
    std::function<void(int step)> run;
  };
  std::vector<Part> parts;

  // Waits for the device's queue (a part is timed to its end).
  void finish() const {
    if (solver) solver->finish();
  }
  std::vector<float> density() const { return solver ? solver->download_density() : state.density; }
  std::vector<float> temperature() const { return solver ? solver->download_temperature() : state.temperature; }
};

std::unique_ptr<Simulation> make_simulation(const DeviceOptions& device, const sim::SmokeParams& p) {
  auto run = std::make_unique<Simulation>();
  if (!device.reference()) {
    run->ctx = std::make_unique<cl::Context>(device.select());
    run->solver = std::make_unique<sim::SmokeSolver>(*run->ctx, p);
    run->where = run->ctx->device().name + " (" + run->ctx->device().platform_name + ")";
  } else {
    run->state = sim::empty_state(p);
  }
  namespace smoke = reference::smoke;
  sim::SmokeSolver* solver = run->solver.get();
  sim::SmokeState& state = run->state;
  // The parameters by value: the parts outlive this call.
  run->parts = solver ? std::vector<Simulation::Part>{{"emit", [solver](int s) { solver->emit(s); }},
                                                      {"forces", [solver](int) { solver->add_forces(); }},
                                                      {"advect_velocity", [solver](int) { solver->advect_velocity(); }},
                                                      {"project", [solver](int) { solver->project(); }},
                                                      {"advect_scalars", [solver](int) { solver->advect_scalars(); }}}
                      : std::vector<Simulation::Part>{{"emit", [&state, p](int s) { smoke::emit(state, p, s); }},
                                                      {"forces", [&state, p](int) { smoke::add_forces(state, p); }},
                                                      {"advect_velocity", [&state, p](int) { smoke::advect_velocity(state, p); }},
                                                      {"project", [&state, p](int) { smoke::project(state, p); }},
                                                      {"advect_scalars", [&state, p](int) { smoke::advect_scalars(state, p); }}};
  return run;
}

// The parameters every frame's header carries.
NrrdKeyValues header_keys(const SimulateOptions& o, int every, DType dtype) {
  const sim::SmokeParams& p = o.params;
  return {
      {"volrender_simulate", std::string("volrender ") + VOLRENDER_VERSION + " simulate, " +
                                 (o.device.reference() ? "reference" : "opencl") + " backend"},
      {"grid", std::to_string(p.dims.x) + " " + std::to_string(p.dims.y) + " " + std::to_string(p.dims.z) +
                   " cells (MAC grid, cell size 1)"},
      {"dt", number(p.dt)}, {"alpha", number(p.alpha)}, {"beta", number(p.beta)}, {"ambient", number(p.ambient)},
      {"vorticity", number(p.vorticity)}, {"pressure_iterations", std::to_string(p.pressure_iterations) + " red-black SOR"},
      {"sor", number(p.sor)}, {"emit_radius", number(p.emit_radius)}, {"emit_height", number(p.emit_height)},
      {"emit_inflow", number(p.emit_inflow)}, {"emit_temperature", number(p.emit_temperature)},
      {"emit_noise", number(p.emit_noise)}, {"steps", std::to_string(o.steps)}, {"every", std::to_string(every)},
      {"density", dtype == DType::float32 ? "as stored, 0..1" : std::string("stored / ") + (dtype == DType::uint16 ? "65535" : "255")},
  };
}

// One frame: density and temperature (float32 as computed) as two NRRD files, or one .vdb with a
// grid each, on the same cells (spacing 1, the first cell's centre at 0.5).
void write_frame(const Simulation& run, const SimulateOptions& o, int f, DType dtype, const NrrdKeyValues& keys) {
  const glm::ivec3 dims = o.params.dims;
  if (vdb_output(o.out)) {
    Volume v;
    v.dims = dims;
    v.source.file_spacing = glm::dvec3(1.0);
    v.source.file_origin = glm::dvec3(0.5);
    v.density = run.density();
    v.channels.push_back(Channel{"temperature", run.temperature(), {}});
    write_vdb(frame_path(o.out, f), v, 0.0);
    return;
  }
  const std::string path = frame_path(o.out, f), tpath = frame_path(temperature_path(o.out), f);
  NrrdKeyValues tkeys = keys;
  for (auto& [key, value] : tkeys)
    if (key == "density") key = "channel", value = "temperature (as stored; its density is " + frame_path(o.out, f) + ")";
  // The temperature first: a frame's density file is there only with its temperature beside it.
  write_nrrd(tpath, frame_grid(tpath, run.temperature(), dims, DType::float32), true, tkeys);
  write_nrrd(path, frame_grid(path, run.density(), dims, dtype), true, keys);
}

struct StepTimes {
  std::vector<double> part_seconds;  // per part, summed over the steps
  double step_seconds = 0;           // all of them
};

// Every step, each part timed; a frame written every `every` steps; progress on stderr.
StepTimes run_steps(Simulation& run, const SimulateOptions& o, int every, DType dtype) {
  using clock = std::chrono::steady_clock;
  const sim::SmokeParams& p = o.params;
  const NrrdKeyValues fixed = header_keys(o, every, dtype);
  StepTimes t;
  t.part_seconds.assign(run.parts.size(), 0.0);
  for (int s = 0; s < o.steps; ++s) {
    throw_if_interrupted();
    for (size_t part = 0; part < run.parts.size(); ++part) {
      const auto t0 = clock::now();
      run.parts[part].run(s);
      run.finish();
      const double seconds = std::chrono::duration<double>(clock::now() - t0).count();
      t.part_seconds[part] += seconds;
      t.step_seconds += seconds;
    }
    if ((s + 1) % every == 0) {
      const int f = (s + 1) / every - 1;
      NrrdKeyValues keys = fixed;
      keys.push_back({"step", std::to_string(s + 1)});
      keys.push_back({"time", number(double(s + 1) * double(p.dt))});
      write_frame(run, o, f, dtype, keys);
    }
    const int width = 40, done = (s + 1) * width / o.steps;
    std::fprintf(stderr, "\rsimulate [%s%s] step %d/%d", std::string(size_t(done), '#').c_str(),
                 std::string(size_t(width - done), '.').c_str(), s + 1, o.steps);
  }
  std::fprintf(stderr, "\n");
  return t;
}

// stdout: the frames written, the grid, the backend, the last projection's residual and the times.
void print_summary(Simulation& run, const SimulateOptions& o, int every, const StepTimes& t) {
  const sim::SmokeParams& p = o.params;
  const int frames = o.steps / every;
  const double per_step = t.step_seconds / o.steps;
  std::printf("wrote %d frame%s: %s .. %s\n", frames, frames == 1 ? "" : "s", frame_path(o.out, 0).c_str(),
              frame_path(o.out, frames - 1).c_str());
  if (vdb_output(o.out))
    std::printf("grids: density, temperature\n");
  else
    std::printf("temperature: %s .. %s\n", frame_path(temperature_path(o.out), 0).c_str(),
                frame_path(temperature_path(o.out), frames - 1).c_str());
  std::printf("grid: %dx%dx%d cells, %d steps, dt %s, %d pressure sweeps a step\n", p.dims.x, p.dims.y, p.dims.z, o.steps,
              number(p.dt).c_str(), p.pressure_iterations);
  std::printf("backend: %s\n", run.where.c_str());
  // The last projection's residual: what is left of the divergence it drives to 0.
  const sim::SmokeState last = run.solver ? run.solver->download() : std::move(run.state);
  float max_div = 0;
  for (float d : reference::smoke::divergence(last, p)) max_div = std::max(max_div, std::fabs(d));
  std::printf("max_divergence: %.3g (after the last projection)\n", double(max_div));
  std::printf("step_ms: %.2f\ncells_per_second: %.4g\nsimulation_s: %.2f\n", 1e3 * per_step,
              double(p.cells()) / per_step, t.step_seconds);
  std::printf("part_ms:");
  for (size_t part = 0; part < run.parts.size(); ++part)
    std::printf(" %s %.2f", run.parts[part].name, 1e3 * t.part_seconds[part] / o.steps);
  std::printf("\n");
}

void run_simulate(SimulateOptions& o) {
  const int every = validate_options(o);
  const DType dtype = *parse_dtype(o.dtype);
  const std::unique_ptr<Simulation> run = make_simulation(o.device, o.params);
  install_interrupt_handler();
  const StepTimes t = run_steps(*run, o, every, dtype);
  print_summary(*run, o, every, t);
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("simulate", "Simulate a smoke plume (Fedkiw, Stam, Jensen 2001) into numbered gzip NRRD or .vdb files");
  auto o = std::make_shared<SimulateOptions>();
  sim::SmokeParams& p = o->params;
  add_device_options(*cmd, o->device);
  cmd->add_option("--out", o->out,
                  "output NAME.nrrd: frames NAME_0000.nrrd ... and their temperature NAME_temperature_0000.nrrd ...; or "
                  "NAME.vdb: frames NAME_0000.vdb ... with the grids density and temperature")
      ->required();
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
  cmd->add_option("--dtype", o->dtype, "stored density (.nrrd): float32, or uint16/uint8 quantised (0..1 to the full range)")
      ->check(CLI::IsMember({"float32", "uint16", "uint8"}))->capture_default_str();
  cmd->callback([o] { run_simulate(*o); });
}

}  // namespace vr::app
