// The device path's TF table (render/lut.h).
#include "render/lut.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "kernels/shared_types.h"
#include "render/emission_table.h"
#include "util/error.h"

namespace vr {
namespace {

// Density clamped to [0,1], NaN -> 0: the table rule's first line.
float clamp_unit(float x) noexcept { return x >= 0.0f ? std::min(x, 1.0f) : 0.0f; }

}  // namespace

std::vector<glm::vec4> bake_lut(const TransferFunction& tf, int size) {
  if (size < kMinLutSize || size > kMaxLutSize)
    throw InputError("transfer-function LUT size " + std::to_string(size) + " is outside [" +
                     std::to_string(kMinLutSize) + ", " + std::to_string(kMaxLutSize) + "]");
  std::vector<glm::vec4> lut(static_cast<std::size_t>(size));
  for (int i = 0; i < size; ++i)
    lut[std::size_t(i)] = tf.evaluate(static_cast<float>(static_cast<double>(i) / static_cast<double>(size - 1)));
  return lut;
}

glm::vec4 lut_sample(const std::vector<glm::vec4>& lut, float density) noexcept {
  if (lut.size() < 2) return lut.empty() ? glm::vec4(0.0f) : lut.front();
  const float t = clamp_unit(density) * static_cast<float>(lut.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(t), lut.size() - 2);
  const float f = t - static_cast<float>(i);
  return lut[i] + f * (lut[i + 1] - lut[i]);
}

float lut_max_alpha(const std::vector<glm::vec4>& lut, float lo, float hi) noexcept {
  if (lut.size() < 2) return lut.empty() ? 0.0f : lut.front().w;
  lo = clamp_unit(lo), hi = clamp_unit(hi);
  if (lo > hi) std::swap(lo, hi);
  float peak = std::max(lut_sample(lut, lo).w, lut_sample(lut, hi).w);
  // Entries whose t lies in [t(lo), t(hi)], with t computed exactly as lut_sample does.
  const float scale = static_cast<float>(lut.size() - 1);
  const auto first = static_cast<std::size_t>(std::ceil(lo * scale));
  const auto last = std::min(static_cast<std::size_t>(std::floor(hi * scale)), lut.size() - 1);
  for (std::size_t i = first; i <= last; ++i) peak = std::max(peak, lut[i].w);
  return peak;
}

float corrected_opacity(float alpha, float dt, float unit_distance) {
  return 1.0f - std::pow(1.0f - std::min(std::max(alpha, 0.0f), 1.0f), dt / unit_distance);
}

std::vector<glm::vec4> make_device_lut(const RenderSettings& s) {
  // Media: the emission colours over t in [0, 1] (zeros when nothing emits: the kernel reads none).
  if (s.classifier == Classifier::media)
    return s.media.emission.empty() ? std::vector<glm::vec4>(size_t(s.lut_size), glm::vec4(0.0f))
                                    : make_emission_table(s.media, s.lut_size);
  if (s.classifier == Classifier::report) {
    // The report's exp(-rho dt) over rho in [0,1], so the kernel calls no exp per sample.
    std::vector<glm::vec4> table(size_t(s.lut_size), glm::vec4(0.0f));
    for (int i = 0; i < s.lut_size; ++i)
      table[size_t(i)].x = float(std::exp(-double(i) / double(s.lut_size - 1) * double(s.dt)));
    return table;
  }
  std::vector<glm::vec4> lut = bake_lut(*s.tf, s.lut_size);
  if (s.blend == Blend::composite)
    for (auto& e : lut) e.w = corrected_opacity(e.w, s.dt, s.opacity_unit_distance);
  return lut;
}

std::vector<glm::vec4> make_preintegration_table(const RenderSettings& s) {
  constexpr int n = VR_PREINT_SIZE, cells = 2 * (n - 1);
  const std::vector<glm::vec4> lut = bake_lut(*s.tf, s.lut_size);
  // Per half-step cell of density (cell c spans [c, c + 1] / cells): straight colour and
  // extinction at its middle; opacity 1 is capped so that its extinction stays finite.
  std::vector<glm::vec3> colour(cells);
  std::vector<double> tau(cells + 1);
  auto extinction = [&](float density) {
    const double a = std::min(double(lut_sample(lut, density).w), 1.0 - 1e-7);
    return a > 0.0 ? -std::log1p(-a) / double(s.opacity_unit_distance) : 0.0;
  };
  for (int c = 0; c < cells; ++c) {
    const float mid = (float(c) + 0.5f) / float(cells);
    colour[size_t(c)] = glm::vec3(lut_sample(lut, mid));
    tau[size_t(c)] = extinction(mid);
  }
  // A segment that spans d table steps has 2d sub-steps of length dt / 2d: each cell's sub-step
  // opacity for that length, once per d rather than once per entry.
  std::vector<float> step_alpha(size_t(n) * size_t(cells));
  for (int d = 1; d < n; ++d)
    for (int c = 0; c < cells; ++c)
      step_alpha[size_t(d) * cells + size_t(c)] = float(-std::expm1(-tau[size_t(c)] * double(s.dt) / (2.0 * d)));
  std::vector<glm::vec4> table(size_t(n) * size_t(n));
  for (int b = 0; b < n; ++b)
    for (int f = 0; f < n; ++f) {
      glm::vec4& e = table[size_t(b) * n + size_t(f)];
      if (f == b) {  // a constant segment: one slab at the entry's own density
        const float density = float(f) / float(n - 1);
        const glm::vec4 tf = lut_sample(lut, density);
        const float a = corrected_opacity(tf.w, s.dt, s.opacity_unit_distance);
        e = glm::vec4(glm::vec3(tf) * a, a);
        continue;
      }
      // The cells from the front density to the back one, in that order (front to back).
      const int d = std::abs(b - f), step = b > f ? 1 : -1;
      const float* alpha = &step_alpha[size_t(d) * cells];
      glm::vec3 C(0.0f);
      float T = 1.0f;
      for (int i = 0, c = b > f ? 2 * f : 2 * f - 1; i < 2 * d; ++i, c += step) {
        const float a = alpha[c];
        C += (T * a) * colour[size_t(c)];
        T *= 1.0f - a;
      }
      e = glm::vec4(C, 1.0f - T);
    }
  return table;
}

float tf_zero_below(const std::vector<glm::vec4>& lut) {
  size_t zeros = 0;
  while (zeros < lut.size() && lut[zeros].w == 0.0f) ++zeros;
  if (zeros == lut.size()) return std::numeric_limits<float>::infinity();
  // Entries i and i+1 both zero for i <= zeros-2, i = (int)(x (size-1)): x < (zeros-1.5)/(size-1).
  if (zeros < 2) return -std::numeric_limits<float>::infinity();
  return float((double(zeros) - 1.5) / double(lut.size() - 1));
}

}  // namespace vr
