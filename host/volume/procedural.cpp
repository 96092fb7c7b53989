// Analytic test fields and the procedural smoke plume.
#include "volume/procedural.h"

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "util/error.h"

namespace vr {
namespace {

constexpr double kPi = 3.14159265358979323846;

// --- Integer hash value noise (identical results on every platform) -----------------------
uint32_t hash3(int x, int y, int z, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B9u;
  h ^= uint32_t(x) * 0x85EBCA6Bu;
  h = (h ^ (h >> 15)) * 0x2C1B3C6Du;
  h ^= uint32_t(y) * 0xC2B2AE35u;
  h = (h ^ (h >> 13)) * 0x297A2D39u;
  h ^= uint32_t(z) * 0x27D4EB2Fu;
  h = (h ^ (h >> 16)) * 0x85EBCA6Bu;
  return h ^ (h >> 16);
}

double lattice(int x, int y, int z, uint32_t seed) { return double(hash3(x, y, z, seed) >> 8) * (1.0 / 16777216.0); }

double smooth(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// Value noise in [0,1) with quintic fade.
double value_noise(glm::dvec3 p, uint32_t seed) {
  const glm::dvec3 f = glm::floor(p);
  const glm::ivec3 i(f);
  const glm::dvec3 t = p - f;
  const double u = smooth(t.x), v = smooth(t.y), w = smooth(t.z);
  double c[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) c[dz][dy][dx] = lattice(i.x + dx, i.y + dy, i.z + dz, seed);
  auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
  const double x00 = lerp(c[0][0][0], c[0][0][1], u), x10 = lerp(c[0][1][0], c[0][1][1], u);
  const double x01 = lerp(c[1][0][0], c[1][0][1], u), x11 = lerp(c[1][1][0], c[1][1][1], u);
  return lerp(lerp(x00, x10, v), lerp(x01, x11, v), w);
}

// Fractal sum, centred on 0, roughly in [-0.5, 0.5].
double fbm(glm::dvec3 p, uint32_t seed, int octaves) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * (value_noise(p, seed + uint32_t(o) * 1013u) - 0.5);
    norm += amp;
    p = p * 2.03 + glm::dvec3(17.1, 5.3, 11.7);
    amp *= 0.5;
  }
  return sum / norm;
}

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// What the plume's density depends on at one height h: the column's axis, radius and thinning,
// the turbulence strength and the fade near the top and bottom. Computed once per row.
struct PlumeRow {
  double h = 0;
  glm::dvec2 axis{0.0};
  double warp = 0, radius = 0, thinning = 0, fade = 0;
  double reach = 0;  // beyond this distance from the axis the density is exactly 0
};

PlumeRow plume_row(double h, double width, uint32_t seed) {
  PlumeRow r;
  r.h = h;
  // The column meanders: its axis drifts with height, more the higher it rises.
  const double drift = 0.35 * width * h;
  r.axis = glm::dvec2(0.5 * width + drift * fbm(glm::dvec3(0.0, h * 2.2, 0.5), seed + 7u, 3),
                      0.5 * width + drift * fbm(glm::dvec3(3.7, h * 2.2, 1.5), seed + 11u, 3));
  // Turbulent domain warp, growing with height (laminar near the emitter).
  r.warp = 0.05 + 0.5 * h;
  // Radius grows with height; the same mass spread wider gets thinner.
  r.radius = 0.025 + 0.2 * std::pow(h, 0.85) * width * 2.0 * 0.5;
  r.thinning = std::pow(0.025 / r.radius, 0.9);
  // Emitter at the bottom and fade-out before the top.
  r.fade = smoothstep(0.0, 0.03, h) * (1.0 - smoothstep(0.8, 0.99, h));
  // rho <= 3.2 core - 0.02 (turbulence <= 2, thinning, fade, wall <= 1) is <= 0 once
  // core = exp(-1.6 d^2) <= 0.00625, i.e. d >= 1.79 radii; the warp moves points by less than
  // warp * 0.18 * 0.5 * sqrt(2) (|fbm| < 0.5). Skipping those points changes no value.
  r.reach = r.fade > 0 ? 1.8 * r.radius + r.warp * 0.18 * 0.75 : -1.0;
  return r;
}

// Plume density at normalized world position p (x,z in [0,w], y = row.h in [0,1]).
float plume_density(glm::dvec3 p, const PlumeRow& row, double width, uint32_t seed) {
  if (glm::length(glm::dvec2(p.x, p.z) - row.axis) >= row.reach) return 0.0f;
  const double h = row.h;
  const glm::dvec3 q = p * 6.0 + glm::dvec3(0.0, -1.5 * h, 0.0);
  const glm::dvec2 offset(fbm(q, seed + 101u, 4), fbm(q + glm::dvec3(5.2, 1.3, 2.8), seed + 202u, 4));
  const glm::dvec2 xz = glm::dvec2(p.x, p.z) + row.warp * 0.18 * offset;
  const double d = glm::length(xz - row.axis) / row.radius;
  const double core = std::exp(-1.6 * d * d);
  // Wisps: small-scale density modulation, stronger higher up.
  const double detail = fbm(p * 14.0 + glm::dvec3(0.0, -3.0 * h, 0.0), seed + 303u, 4);
  const double turbulence = std::clamp(1.0 + (0.4 + 1.6 * h) * 2.0 * detail, 0.0, 2.0);
  // Fade-out before the side walls.
  const double wall = smoothstep(0.0, 0.06, std::min({p.x, width - p.x, p.z, width - p.z}));
  const double rho = 1.6 * core * row.thinning * turbulence * row.fade * wall - 0.02;
  return float(std::clamp(rho, 0.0, 1.0));
}

}  // namespace

float LinearField::value(glm::dvec3 p) const { return float(0.5 * p.x + 0.3 * p.y + 0.2 * p.z); }
glm::dvec3 LinearField::gradient(glm::dvec3) const { return {0.5, 0.3, 0.2}; }

float SphereField::value(glm::dvec3 p) const {
  const double r = glm::length(p - glm::dvec3(0.5));
  return float(0.5 * (1.0 - std::tanh((r - 0.35) / 0.08)));
}
glm::dvec3 SphereField::gradient(glm::dvec3 p) const {
  const glm::dvec3 d = p - glm::dvec3(0.5);
  const double r = glm::length(d);
  if (r == 0) return glm::dvec3(0.0);
  const double th = std::tanh((r - 0.35) / 0.08);
  return d / r * (-0.5 * (1.0 - th * th) / 0.08);
}

float MarschnerLobbField::value(glm::dvec3 p) const {
  constexpr double fm = 6.0, alpha = 0.25;
  const glm::dvec3 q = 2.0 * p - 1.0;
  const double r = std::sqrt(q.x * q.x + q.y * q.y);
  const double rho_r = std::cos(2 * kPi * fm * std::cos(kPi * r / 2));
  return float((1.0 - std::sin(kPi * q.z / 2) + alpha * (1.0 + rho_r)) / (2.0 * (1.0 + alpha)));
}
glm::dvec3 MarschnerLobbField::gradient(glm::dvec3 p) const {
  constexpr double fm = 6.0, alpha = 0.25;
  const glm::dvec3 q = 2.0 * p - 1.0;
  const double r = std::sqrt(q.x * q.x + q.y * q.y);
  const double k = 1.0 / (2.0 * (1.0 + alpha));
  // d rho_r / dr = sin(2 pi fm cos(pi r/2)) * 2 pi fm * sin(pi r/2) * pi/2
  const double drho_dr = std::sin(2 * kPi * fm * std::cos(kPi * r / 2)) * 2 * kPi * fm * std::sin(kPi * r / 2) * kPi / 2;
  glm::dvec3 g(0.0);
  if (r > 0) {
    g.x = k * alpha * drho_dr * q.x / r;
    g.y = k * alpha * drho_dr * q.y / r;
  }
  g.z = -k * std::cos(kPi * q.z / 2) * kPi / 2;
  return 2.0 * g;  // dq/dp = 2
}

ProceduralSpec parse_procedural_spec(const std::string& text) {
  ProceduralSpec spec;
  const auto colon = text.find(':');
  spec.name = text.substr(0, colon);
  if (spec.name != "linear" && spec.name != "sphere" && spec.name != "marschner-lobb" && spec.name != "plume")
    throw InputError("unknown procedural volume '" + spec.name + "' (expected linear, sphere, marschner-lobb or plume)");
  if (colon != std::string::npos) {
    const std::string n = text.substr(colon + 1);
    char* end = nullptr;
    const long v = std::strtol(n.c_str(), &end, 10);
    if (n.empty() || *end != '\0' || v < 2 || v > 1024)
      throw InputError("procedural size '" + n + "' must be an integer in [2, 1024]");
    spec.size = int(v);
  }
  if (spec.size == 0) spec.size = spec.name == "plume" ? 128 : 64;
  if (spec.name == "plume" && spec.size < 4) throw InputError("plume size must be at least 4");
  return spec;
}

Volume sample_field(const AnalyticField& field, int n, const std::string& name) {
  Volume v;
  v.dims = glm::ivec3(n);
  v.density.resize(v.voxel_count());
  const double h = 1.0 / (n - 1);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) v.density[v.index(i, j, k)] = field.value(glm::dvec3(i, j, k) * h);
  v.source.name = name;
  v.source.format = "procedural";
  v.source.file_spacing = glm::dvec3(h);
  const glm::vec2 r = value_range(v.density);
  v.source.raw_min = r.x;
  v.source.raw_max = r.y;
  place_in_world(v, WorldUnits::normalized);
  return v;
}

Volume make_plume(int n, uint32_t seed) {
  Volume v;
  v.dims = glm::ivec3(n / 2, n, n / 2);
  v.density.resize(v.voxel_count());
  const double h = 1.0 / (n - 1);
  const double width = (n / 2 - 1) * h;
  // Slices are independent: split them over threads (the result does not depend on the split).
  const unsigned threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<PlumeRow> rows(size_t(v.dims.y));
  for (int j = 0; j < v.dims.y; ++j) rows[size_t(j)] = plume_row(j * h, width, seed);
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      for (int k = int(t); k < v.dims.z; k += int(threads))
        for (int j = 0; j < v.dims.y; ++j)
          for (int i = 0; i < v.dims.x; ++i)
            v.density[v.index(i, j, k)] = plume_density(glm::dvec3(i, j, k) * h, rows[size_t(j)], width, seed);
    });
  for (auto& th : pool) th.join();
  v.source.name = "plume:" + std::to_string(n);
  v.source.format = "procedural";
  v.source.file_spacing = glm::dvec3(h);
  const glm::vec2 r = value_range(v.density);
  v.source.raw_min = r.x;
  v.source.raw_max = r.y;
  place_in_world(v, WorldUnits::normalized);
  return v;
}

Volume make_procedural(const std::string& spec_text, uint32_t seed) {
  const ProceduralSpec spec = parse_procedural_spec(spec_text);
  const std::string name = spec.name + ":" + std::to_string(spec.size);
  if (spec.name == "plume") return make_plume(spec.size, seed);
  if (spec.name == "linear") return sample_field(LinearField{}, spec.size, name);
  if (spec.name == "sphere") return sample_field(SphereField{}, spec.size, name);
  return sample_field(MarschnerLobbField{}, spec.size, name);
}

}  // namespace vr
