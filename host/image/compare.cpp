// Difference metrics and heat map.
#include "image/compare.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "util/error.h"

namespace vr {

ImageDiff compare_images(const Image& a, const Image& b, glm::vec3 background) {
  if (a.width != b.width || a.height != b.height) throw Error(kExitInternal, "images differ in size");
  ImageDiff d;
  d.width = a.width;
  d.height = a.height;
  d.per_pixel.resize(a.pixels.size());
  double sum = 0;
  size_t over = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec3 ca = glm::clamp(over_background(a.pixels[i], background), 0.0f, 1.0f);
    const glm::vec3 cb = glm::clamp(over_background(b.pixels[i], background), 0.0f, 1.0f);
    float m = 0;
    for (int c = 0; c < 3; ++c) {
      const float e = std::fabs(ca[c] - cb[c]);
      m = std::max(m, e);
      sum += e;
    }
    // A NaN or infinite pixel on either side is as wrong as a pixel can be (the clamp and the
    // maxima above would otherwise let a NaN pass as no error).
    const glm::vec4 pa = a.pixels[i], pb = b.pixels[i];
    for (int c = 0; c < 4; ++c)
      if (!std::isfinite(pa[c]) || !std::isfinite(pb[c])) m = std::numeric_limits<float>::infinity();
    d.per_pixel[i] = m;
    d.max_abs_error = std::max(d.max_abs_error, double(m));
    over += m > 1.0f / 255.0f;
  }
  const size_t n = std::max<size_t>(a.pixels.size(), 1);
  d.mean_abs_error = sum / double(3 * n);
  d.frac_over_1_255 = double(over) / double(n);
  return d;
}

bool within(const ImageDiff& d, const Tolerance& t) {
  return d.max_abs_error <= t.max_abs && d.frac_over_1_255 <= t.max_frac_over;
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
