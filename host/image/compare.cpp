// Difference metrics and heat map.
#include "image/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace vr {

ImageDiff compare_images(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height) throw Error(kExitFailure, "images differ in size");
  ImageDiff d;
  d.width = a.width;
  d.height = a.height;
  d.per_pixel.resize(a.pixels.size());
  double sum = 0, alpha_sum = 0;
  size_t over = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec4 pa = a.pixels[i], pb = b.pixels[i];
    float m = 0;
    for (int c = 0; c < 4; ++c) {
      const float e = std::fabs(pa[c] - pb[c]);
      // A NaN or infinite channel on either side is as wrong as a pixel can be (std::max would
      // otherwise let a NaN pass as no error).
      const float err = std::isfinite(pa[c]) && std::isfinite(pb[c]) ? e : std::numeric_limits<float>::infinity();
      m = std::max(m, err);
      sum += err;
      if (c == 3) {
        alpha_sum += err;
        d.max_alpha_error = std::max(d.max_alpha_error, double(err));
      }
    }
    d.per_pixel[i] = m;
    d.max_abs_error = std::max(d.max_abs_error, double(m));
    over += m > 1.0f / 255.0f;
  }
  const size_t n = std::max<size_t>(a.pixels.size(), 1);
  d.mean_abs_error = sum / double(4 * n);
  d.mean_alpha_error = alpha_sum / double(n);
  d.mean_color_error = (sum - alpha_sum) / double(3 * n);
  d.frac_over_1_255 = double(over) / double(n);
  return d;
}

bool within(const ImageDiff& d, const Tolerance& t) {
  return d.max_abs_error <= t.max_abs && d.frac_over_1_255 <= t.max_frac_over && d.mean_abs_error <= t.max_mean;
}

void write_diff_heatmap(const std::string& path, const ImageDiff& d, double full_scale) {
  std::vector<glm::vec3> rgb(d.per_pixel.size());
  for (size_t i = 0; i < rgb.size(); ++i) {
    const float x = float(std::min(1.0, double(d.per_pixel[i]) / full_scale));
    // Black for no difference, then blue -> cyan -> yellow -> red.
    rgb[i] = x <= 0.0f ? glm::vec3(0.0f)
                       : glm::clamp(glm::vec3(1.5f - std::fabs(4.0f * x - 3.0f), 1.5f - std::fabs(4.0f * x - 2.0f),
                                              1.5f - std::fabs(4.0f * x - 1.0f)),
                                    0.0f, 1.0f);
  }
  write_png_rgb(path, d.width, d.height, rgb, 1.0f);
}

}  // namespace vr
