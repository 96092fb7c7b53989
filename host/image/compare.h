// Image comparison for `volrender compare` and the tests: per-channel differences of what the
// renderers produce, premultiplied linear colour and accumulated opacity, unclamped (a colour
// error above 1 or an opacity error counts, whatever the background or the encoding would hide).
#pragma once
#include <string>

#include "image/image.h"

namespace vr {

struct ImageDiff {
  double max_abs_error = 0;    // largest difference of any channel, colour or alpha
  double mean_abs_error = 0;   // mean over all four channels of all pixels
  double max_alpha_error = 0, mean_alpha_error = 0;  // of the alpha channel alone
  double mean_color_error = 0;                        // mean over the three colour channels
  double frac_over_1_255 = 0;  // fraction of pixels with a channel off by more than 1/255
  int width = 0, height = 0;
  std::vector<float> per_pixel;  // max channel difference per pixel (for the heat map)
};

// Throws vr::Error when the sizes differ.
ImageDiff compare_images(const Image& a, const Image& b);

// Pass/fail rule: max_abs_error <= max_abs, frac_over_1_255 <= max_frac_over and
// mean_abs_error <= max_mean.
struct Tolerance {
  double max_abs = 0;
  double max_frac_over = 0;
  double max_mean = 1.0;
};
bool within(const ImageDiff& d, const Tolerance& t);

// Nearest-neighbour interpolation, device against reference: a sample exactly between two voxels
// may round to either side, so a few pixels may differ by any amount. At most this fraction of
// pixels off by more than 1/255, and this mean error over all channels (docs/accuracy.md).
inline constexpr double kNearestMaxFracOver = 0.005;
inline constexpr double kNearestMaxMean = 0.5 / 255.0;

// Heat map PNG: black = equal, through the jet colours to red at `full_scale` difference.
void write_diff_heatmap(const std::string& path, const ImageDiff& d, double full_scale);

}  // namespace vr
