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
  // Per pixel, when the render was asked for it (RenderSettings::depth), else empty: distance
  // along the ray in world units, +inf where nothing (docs/conventions.md).
  std::vector<float> depth;
  Image() = default;
  Image(int w, int h) : width(w), height(h), pixels(size_t(w) * size_t(h), glm::vec4(0.0f)) {}
  glm::vec4& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const glm::vec4& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

// C + (1 - A) * background, linear RGB.
glm::vec3 over_background(const glm::vec4& pixel, const glm::vec3& background);

enum class ExrType { half, float32 };

struct EncodeOptions {
  glm::vec3 background{0.0f};
  float gamma = 2.2f;  // PNG values are encoded as v^(1/gamma); 1 = linear
  bool alpha = false;  // PNG: RGBA, un-premultiplied colour, no background
  int bit_depth = 8;   // PNG: 8 or 16 bits a channel
  ExrType exr_type = ExrType::half;  // EXR colour channels (Z is always float32)
};

// True for the extensions write_image knows (.png, .pfm, .exr), case-insensitive.
bool is_image_path(const std::string& path);

// The bytes write_image() writes for `format` ("png", "pfm" or "exr"), in memory (the Python
// module's save() and Jupyter display go through here too).
std::string encode_image(const Image& image, const EncodeOptions& options, const std::string& format);

// Writes by extension: .png (8 or 16 bits, gamma-encoded, over the background or with alpha),
// .pfm (float32 linear RGB over the background) or .exr (linear premultiplied RGBA, half or
// float, plus a float32 Z channel when the image has depth). The file is written next to the
// target and renamed into place, so a failure leaves the old file or nothing. Throws InputError
// for an unknown extension or unwritable path.
void write_image(const std::string& path, const Image& image, const EncodeOptions& options);

// Writes the image's depth as a one-channel float32 PFM ("Pf"); atomically.
void write_depth_pfm(const std::string& path, const Image& image);

// 8-bit RGB rows, top row first, for a plain (non-premultiplied) linear float RGB buffer.
void write_png_rgb(const std::string& path, int width, int height, const std::vector<glm::vec3>& rgb, float gamma);

// Interleaved 8-bit RGB of an image over the background, gamma-encoded like the 8-bit PNG
// (the frames a video encoder is fed).
std::vector<unsigned char> encode_rgb8(const Image& image, const EncodeOptions& options);

// Reads a PFM written by write_image (colour "PF" only); throws InputError on malformed files.
std::vector<glm::vec3> read_pfm(const std::string& path, int& width, int& height);
// Reads the R, G, B channels of an OpenEXR file (ours, or another renderer's such as OpenVDB's
// vdb_render), top row first; throws InputError when it cannot.
std::vector<glm::vec3> read_exr_rgb(const std::string& path, int& width, int& height);
// A .pfm or .exr by its extension: the linear RGB `volrender diff` compares.
std::vector<glm::vec3> read_linear_rgb(const std::string& path, int& width, int& height);
// Reads a one-channel PFM ("Pf") as written by write_depth_pfm.
std::vector<float> read_pfm_gray(const std::string& path, int& width, int& height);

}  // namespace vr
