// Image comparison for `volrender compare` and the tests: per-channel differences of the
// displayed linear RGB (composited over the background and clamped to [0,1], as encoded).
#pragma once
#include <string>

#include "image/image.h"

namespace vr {

struct ImageDiff {
  double max_abs_error = 0;    // largest channel difference
  double mean_abs_error = 0;   // mean over all channels of all pixels
  double frac_over_1_255 = 0;  // fraction of pixels with a channel off by more than 1/255
  int width = 0, height = 0;
  std::vector<float> per_pixel;  // max channel difference per pixel (for the heat map)
};

// Throws vr::Error when the sizes differ.
ImageDiff compare_images(const Image& a, const Image& b, glm::vec3 background);

// Pass/fail rule: max_abs_error <= max_abs and frac_over_1_255 <= max_frac_over.
struct Tolerance {
  double max_abs = 0;
  double max_frac_over = 0;
};
bool within(const ImageDiff& d, const Tolerance& t);

// Heat map PNG: black = equal, through the jet colours to red at `full_scale` difference.
void write_diff_heatmap(const std::string& path, const ImageDiff& d, double full_scale);

}  // namespace vr
