// Byte encoders behind write_image (host/image/image.h), each in its own file with its library:
// PNG through libpng, OpenEXR through its C++ API. They return the file's bytes, which the
// caller writes atomically.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "image/image.h"

namespace vr::detail {

// `samples`: width * height * channels values, rows top first, each below 2^bit_depth.
// channels 1..4 (gray, gray+alpha, RGB, RGBA), bit_depth 8 or 16.
std::string encode_png(int width, int height, int channels, int bit_depth, const std::vector<uint16_t>& samples);

// Linear premultiplied RGBA (half or float) and, when image.depth is set, a float32 Z channel.
std::string encode_exr(const Image& image, ExrType type);

}  // namespace vr::detail
