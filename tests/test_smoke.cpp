// The smoke solver (host/scene/smoke_model.h) on small grids: the projection's divergence bound, exact
// advection of constant and uniformly translated fields, conservation of density in a closed
// box, the device against the reference step by step, identical bytes on one device, and the
// `simulate` command's outputs and errors.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <sstream>

#include <catch2/catch.hpp>

#include "device_fixture.h"
#include "reference/smoke_solver.h"
#include "run_cli.h"
#include "sim/smoke_solver.h"
#include "volume/default_scene.h"
#include "volume/load.h"

using namespace vr;
using sim::SmokeParams;
using sim::SmokeState;
namespace ref = vr::reference::smoke;

namespace {

SmokeParams small_params(glm::ivec3 dims = {12, 16, 10}) {
  SmokeParams p;
  p.dims = dims;
  p.emit_radius = 3.0f;
  p.emit_height = 3.0f;
  return p;
}

void fill_random(std::vector<float>& values, unsigned seed, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(lo, hi);
  for (float& x : values) x = dist(rng);
}

// A state with smoke, heat and a swirling, not divergence-free velocity.
SmokeState random_state(const SmokeParams& p, unsigned seed) {
  SmokeState s = sim::empty_state(p);
  fill_random(s.density, seed, 0.0f, 1.0f);
  fill_random(s.temperature, seed + 1, 0.0f, 1.0f);
  fill_random(s.u, seed + 2, -1.5f, 1.5f);
  fill_random(s.v, seed + 3, -1.5f, 1.5f);
  fill_random(s.w, seed + 4, -1.5f, 1.5f);
  return s;
}

float max_abs(const std::vector<float>& v) {
  float m = 0;
  for (float x : v) m = std::max(m, std::fabs(x));
  return m;
}

float max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  REQUIRE(a.size() == b.size());
  float m = 0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

double sum(const std::vector<float>& v) {
  double t = 0;
  for (float x : v) t += x;
  return t;
}

// A solver step on the device from `s`, the state it leaves.
SmokeState device_run(const SmokeParams& p, const SmokeState& s, const std::function<void(sim::SmokeSolver&)>& f) {
  sim::SmokeSolver solver(test::device_context(), p);
  solver.upload(s);
  f(solver);
  return solver.download();
}

}  // namespace

// Measured: 300 sweeps on 12x16x10 from p = 0 bring max|div| from 6.6 to 3e-5 on both
// backends; the bound is 1e-4 (absolute; the velocities are up to 1.5 cells per unit time).
TEST_CASE("smoke: the projection leaves max |div| below 1e-4 after 300 sweeps", "[smoke]") {
  SmokeParams p = small_params();
  p.pressure_iterations = 300;
  const SmokeState s0 = random_state(p, 7);
  REQUIRE(max_abs(ref::divergence(s0, p)) > 1.0f);
  SmokeState s = s0;
  ref::project(s, p);
  CHECK(max_abs(ref::divergence(s, p)) < 1e-4f);
  // Fewer sweeps leave more: the bound is the solver's, not the field's.
  SmokeParams few = p;
  few.pressure_iterations = 5;
  SmokeState t = s0;
  ref::project(t, few);
  CHECK(max_abs(ref::divergence(t, few)) > 1e-2f);
}

TEST_CASE("smoke: the device projection leaves max |div| below 1e-4 after 300 sweeps", "[smoke][device]") {
  SmokeParams p = small_params();
  p.pressure_iterations = 300;
  const SmokeState s = device_run(p, random_state(p, 7), [](sim::SmokeSolver& d) { d.project(); });
  CHECK(max_abs(ref::divergence(s, p)) < 1e-4f);
}

TEST_CASE("smoke: advecting a constant field keeps it exactly", "[smoke][device]") {
  const SmokeParams p = small_params();
  SmokeState s = random_state(p, 11);
  std::fill(s.density.begin(), s.density.end(), 0.37f);
  std::fill(s.temperature.begin(), s.temperature.end(), 0.81f);
  SmokeState r = s;
  ref::advect_scalars(r, p);
  const SmokeState d = device_run(p, s, [](sim::SmokeSolver& x) { x.advect_scalars(); });
  for (const SmokeState* out : {static_cast<const SmokeState*>(&r), &d}) {
    CHECK(std::all_of(out->density.begin(), out->density.end(), [](float x) { return x == 0.37f; }));
    CHECK(std::all_of(out->temperature.begin(), out->temperature.end(), [](float x) { return x == 0.81f; }));
  }
}

// u = 1, v = 0.5, w = 0 and dt = 2: every interior value moves by exactly 2 cells in x and 1 in y
// (the back-traced points land on cell centres, where trilinear weights are 0 and 1).
TEST_CASE("smoke: a uniform velocity translates a field by the expected cells", "[smoke][device]") {
  SmokeParams p = small_params();
  p.dt = 2.0f;
  SmokeState s = random_state(p, 13);
  std::fill(s.u.begin(), s.u.end(), 1.0f);
  std::fill(s.v.begin(), s.v.end(), 0.5f);
  std::fill(s.w.begin(), s.w.end(), 0.0f);
  SmokeState r = s;
  ref::advect_scalars(r, p);
  const SmokeState d = device_run(p, s, [](sim::SmokeSolver& x) { x.advect_scalars(); });
  const glm::ivec3 n = p.dims;
  auto at = [&](const std::vector<float>& f, int i, int j, int k) { return f[size_t(i + n.x * (j + n.y * k))]; };
  int checked = 0;
  for (int k = 0; k < n.z; ++k)
    for (int j = 1; j < n.y; ++j)
      for (int i = 2; i < n.x; ++i) {
        REQUIRE(at(r.density, i, j, k) == at(s.density, i - 2, j - 1, k));
        REQUIRE(at(d.density, i, j, k) == at(s.density, i - 2, j - 1, k));
        REQUIRE(at(d.temperature, i, j, k) == at(s.temperature, i - 2, j - 1, k));
        ++checked;
      }
  CHECK(checked == (n.x - 2) * (n.y - 1) * n.z);
}

// A closed box in effect: no inflow, and the smoke, lifted by heat alone, does not reach the open
// top in 24 steps. The density in the box is what the emitter put in (sum over steps of 1 - d in
// its cells) within 3 % (semi-Lagrangian advection does not conserve exactly; measured: 0.8 % on both
// backends, 105.0 in the box of 105.8 emitted).
TEST_CASE("smoke: total density equals the emitted amount while nothing leaves the box", "[smoke][device]") {
  SmokeParams p = small_params({16, 32, 16});
  p.emit_inflow = 0.0f;
  p.emit_noise = 0.0f;
  p.beta = 0.1f;
  SmokeState mask_state = sim::empty_state(p);
  ref::emit(mask_state, p, 0);
  auto run = [&](bool device) {
    SmokeState s = sim::empty_state(p);
    std::unique_ptr<sim::SmokeSolver> solver;
    if (device) solver = std::make_unique<sim::SmokeSolver>(test::device_context(), p);
    double emitted = 0;
    for (int step = 0; step < 24; ++step) {
      for (size_t c = 0; c < s.density.size(); ++c)
        if (mask_state.density[c] == 1.0f) emitted += 1.0 - double(s.density[c]);
      if (device) {
        solver->step(step);
        s = solver->download();
      } else {
        ref::step(s, p, step);
      }
    }
    const glm::ivec3 n = p.dims;
    float top = 0;  // the highest density in the top four rows
    for (int k = 0; k < n.z; ++k)
      for (int j = n.y - 4; j < n.y; ++j)
        for (int i = 0; i < n.x; ++i) top = std::max(top, s.density[size_t(i + n.x * (j + n.y * k))]);
    CHECK(top < 1e-3f);
    const double total = sum(s.density);
    INFO((device ? "device" : "reference") << ": emitted " << emitted << ", in the box " << total);
    CHECK(emitted > 50.0);
    CHECK(std::fabs(total - emitted) < 0.03 * emitted);
  };
  run(false);
  run(true);
}

// Each step from the same state on both backends. Tolerances (absolute; the fields are O(1)):
// emit within 1 ulp of the inflow (4e-7: the device may fuse the noise term's multiply-add, exact
// only for noise values like 0.5); forces, advection 1e-5 (float rounding of the same formulas, fma contraction on
// the device); the projection 1e-4 (40 sweeps of rounding). Measured on PoCL: at most 1.5e-6.
TEST_CASE("smoke: device and reference agree step by step", "[smoke][device]") {
  const SmokeParams p = small_params();
  SmokeState s = sim::empty_state(p);
  for (int i = 0; i < 12; ++i) ref::step(s, p, i);  // a developed plume, not noise
  REQUIRE(max_abs(s.density) > 0.5f);
  struct Stage {
    const char* name;
    std::function<void(SmokeState&)> reference;
    std::function<void(sim::SmokeSolver&)> device;
    float tolerance;
  };
  const std::vector<Stage> stages = {
      {"emit", [&](SmokeState& x) { ref::emit(x, p, 12); }, [](sim::SmokeSolver& d) { d.emit(12); }, 4e-7f},
      {"add_forces", [&](SmokeState& x) { ref::add_forces(x, p); }, [](sim::SmokeSolver& d) { d.add_forces(); }, 1e-5f},
      {"advect_velocity", [&](SmokeState& x) { ref::advect_velocity(x, p); }, [](sim::SmokeSolver& d) { d.advect_velocity(); }, 1e-5f},
      {"project", [&](SmokeState& x) { ref::project(x, p); }, [](sim::SmokeSolver& d) { d.project(); }, 1e-4f},
      {"advect_scalars", [&](SmokeState& x) { ref::advect_scalars(x, p); }, [](sim::SmokeSolver& d) { d.advect_scalars(); }, 1e-5f},
      {"step", [&](SmokeState& x) { ref::step(x, p, 12); }, [](sim::SmokeSolver& d) { d.step(12); }, 1e-4f},
  };
  for (const Stage& stage : stages) {
    SmokeState r = s;
    stage.reference(r);
    const SmokeState d = device_run(p, s, stage.device);
    INFO(stage.name);
    float worst = 0;
    for (auto field : {&SmokeState::density, &SmokeState::temperature, &SmokeState::pressure, &SmokeState::u,
                       &SmokeState::v, &SmokeState::w})
      worst = std::max(worst, max_abs_diff(r.*field, d.*field));
    INFO("max abs difference " << worst);
    CHECK(worst <= stage.tolerance);
    // The step did something: the comparison is not between two unchanged copies.
    float moved = 0;
    for (auto field : {&SmokeState::density, &SmokeState::pressure, &SmokeState::u, &SmokeState::v})
      moved = std::max(moved, max_abs_diff(r.*field, s.*field));
    CHECK(moved > 1e-3f);
  }
}

TEST_CASE("smoke: the same parameters give the same bytes twice on one device", "[smoke][device]") {
  const SmokeParams p = small_params();
  auto run = [&] {
    sim::SmokeSolver solver(test::device_context(), p);
    for (int i = 0; i < 8; ++i) solver.step(i);
    return solver.download();
  };
  const SmokeState a = run(), b = run();
  for (auto field : {&SmokeState::density, &SmokeState::temperature, &SmokeState::pressure, &SmokeState::u,
                     &SmokeState::v, &SmokeState::w}) {
    REQUIRE((a.*field).size() == (b.*field).size());
    CHECK(std::memcmp((a.*field).data(), (b.*field).data(), (a.*field).size() * sizeof(float)) == 0);
  }
  CHECK(max_abs(a.density) > 0.5f);
}

TEST_CASE("smoke: the default scene is embedded, with densities as stored", "[smoke]") {
  const Volume v = load_default_scene(LoadOptions{});
  CHECK(v.dims == glm::ivec3(96, 144, 96));
  const auto [lo, hi] = std::minmax_element(v.density.begin(), v.density.end());
  CHECK(*lo >= 0.0f);
  CHECK(*hi <= 1.0f);
  CHECK(*hi > 0.99f);  // the emitter
  CHECK(v.source.name == kDefaultSceneName);
}

TEST_CASE("simulate writes numbered gzip NRRD frames with the parameters in their headers", "[smoke][cli]") {
  const std::string base = "/tmp/vr_smoke_" + std::to_string(::getpid());
  for (const char* backend : {"reference", "opencl"}) {
    if (std::string(backend) == "opencl") test::device_context();  // fails clearly without a device
    const std::string out = base + "_" + backend + ".nrrd";
    const auto r = test::run_volrender(std::string("simulate --backend ") + backend +
                                       " --dims 8,12,8 --steps 4 --every 2 --emit-radius 2 --dt 0.5 --dtype uint16 --out " + out);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(r.out.find("cells_per_second: ") != std::string::npos);
    CHECK(r.out.find("max_divergence: ") != std::string::npos);
    // The five parts' times add up to the step time (each printed to 0.01 ms).
    {
      const size_t at_step = r.out.find("step_ms: "), at_parts = r.out.find("part_ms:");
      REQUIRE(at_step != std::string::npos);
      REQUIRE(at_parts != std::string::npos);
      const double step_ms = std::stod(r.out.substr(at_step + 9));
      std::istringstream parts(r.out.substr(at_parts + 8, r.out.find('\n', at_parts) - at_parts - 8));
      std::string name;
      double ms = 0, sum = 0;
      int count = 0;
      while (parts >> name >> ms) sum += ms, ++count;
      CHECK(count == 5);
      CHECK(std::fabs(sum - step_ms) <= 0.05 + 1e-3 * step_ms);
    }
    for (int f = 0; f < 2; ++f) {
      const std::string path = base + "_" + backend + "_000" + std::to_string(f) + ".nrrd";
      const std::string text = test::read_text(path);
      CHECK(text.find("encoding: gzip\n") != std::string::npos);
      CHECK(text.find("type: uint16\n") != std::string::npos);
      CHECK(text.find("\ndt:=0.5\n") != std::string::npos);
      CHECK(text.find("\nstep:=" + std::to_string(2 * (f + 1)) + "\n") != std::string::npos);
      const StoredGrid g = load_stored_grid(path, LoadOptions{});
      CHECK(g.dims == glm::ivec3(8, 12, 8));
      CHECK(stored_range(g).second == 65535.0);  // the emitter's density 1
      std::remove(path.c_str());
      // The temperature beside it (docs/media.md), float32 whatever --dtype.
      const std::string temperature = base + "_" + backend + "_temperature_000" + std::to_string(f) + ".nrrd";
      CHECK(test::read_text(temperature).find("type: float\n") != std::string::npos);
      CHECK(stored_range(load_stored_grid(temperature, LoadOptions{})).second == 1.0);  // --emit-temperature
      std::remove(temperature.c_str());
    }
    CHECK_FALSE(test::read_text(base + "_" + backend + "_0002.nrrd").size() > 0);
  }
}

TEST_CASE("simulate refuses every bad value with exit 2 and one line", "[smoke][cli]") {
  const std::string out = " --out /tmp/vr_smoke_bad_" + std::to_string(::getpid()) + ".nrrd";
  const std::vector<std::string> bad = {
      "--steps 0",          "--steps x",           "--every 0",           "--steps 10 --every 3",
      "--dims 1,8,8",       "--dims 8,8",          "--dims 8,a,8",        "--dims 8,2000,8",
      "--dt 0",             "--dt -1",             "--dt nan",            "--dt 1000",
      "--alpha inf",        "--beta nan",          "--ambient 1e9",       "--vorticity nan",
      "--emit-inflow inf",  "--emit-temperature nan", "--pressure-iterations 0", "--sor 0",
      "--sor 2",            "--sor nan",           "--emit-radius 0",     "--emit-radius -2",
      "--emit-height 0",    "--emit-height 13",    "--emit-noise -0.1",   "--emit-noise 3",
      "--dtype int32",      "--backend cuda",      "--bogus 1",
  };
  for (const std::string& args : bad) {
    auto unless = [&](const char* flag, const char* fallback) { return args.find(flag) == std::string::npos ? std::string(fallback) : ""; };
    const auto r = test::run_volrender("simulate " + unless("--backend", "--backend reference ") + unless("--dims", "--dims 8,12,8 ") +
                                       unless("--steps", "--steps 2 ") + args + out);
    INFO(args << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.rfind("volrender: ", 0) == 0);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  for (const std::string& args : {std::string("--out /tmp/x.png"), std::string("--out /nonexistent-dir/x.nrrd"), std::string("")}) {
    const auto r = test::run_volrender("simulate --backend reference --dims 8,12,8 --steps 2 " + args);
    INFO(args << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.rfind("volrender: ", 0) == 0);
  }
}
