// Rendered images and their encodings. A rendered pixel holds premultiplied linear colour C and
// accumulated opacity A; the encoders composite it over the background (or keep alpha).
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace vr {

static_assert(sizeof(glm::vec4) == 16, "pixels are read back as float4");

struct Image {
  int width = 0, height = 0;
  std::vector<glm::vec4> pixels;  // row 0 at the top; rgb = premultiplied colour, a = opacity
  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h), glm::vec4(0.0f)) {}
  glm::vec4& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const glm::vec4& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

// C + (1 - A) * background, linear RGB.
glm::vec3 over_background(const glm::vec4& pixel, const glm::vec3& background);

struct EncodeOptions {
  glm::vec3 background{0.0f};
  float gamma = 2.2f;  // PNG values are encoded as v^(1/gamma); 1 = linear
  bool alpha = false;  // PNG: RGBA, un-premultiplied colour, no background
};

// The bytes of a .png (8-bit, gamma-encoded RGB over the background, or RGBA with `alpha`) or a
// .pfm (float32 linear RGB over the background) of the image; `format` is "png" or "pfm".
std::string encode_image(const Image& image, const EncodeOptions& options, const std::string& format);

// Writes .png (8-bit) or .pfm (float32 linear RGB over the background), chosen by extension.
// The file is written next to the target and renamed into place, so a failure leaves the old
// file or nothing. Throws InputError for an unknown extension or unwritable path.
void write_image(const std::string& path, const Image& image, const EncodeOptions& options);

// 8-bit RGB rows, top row first, for a plain (non-premultiplied) linear float RGB buffer.
void write_png_rgb(const std::string& path, int width, int height, const std::vector<glm::vec3>& rgb, float gamma);

// Reads a PFM written by write_image (colour "PF" only); throws InputError on malformed files.
std::vector<glm::vec3> read_pfm(const std::string& path, int& width, int& height);

// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
void write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace vr
