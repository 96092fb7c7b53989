// The device path's TF table (render/lut.h).
#include "render/lut.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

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

float tf_zero_below(const std::vector<glm::vec4>& lut) {
  size_t zeros = 0;
  while (zeros < lut.size() && lut[zeros].w == 0.0f) ++zeros;
  if (zeros == lut.size()) return std::numeric_limits<float>::infinity();
  // Entries i and i+1 both zero for i <= zeros-2, i = (int)(x (size-1)): x < (zeros-1.5)/(size-1).
  if (zeros < 2) return -std::numeric_limits<float>::infinity();
  return float((double(zeros) - 1.5) / double(lut.size() - 1));
}

}  // namespace vr
