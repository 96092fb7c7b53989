// write_image: the format by extension and PFM encoding (PNG and EXR bytes come from
// host/image/png.cpp and exr.cpp; util/file.h writes the file).
#include "image/image.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "image/encoders.h"
#include "util/error.h"
#include "util/file.h"
#include "util/path.h"

namespace vr {
namespace {

unsigned char encode8(float v, float inv_gamma) {
  v = std::clamp(v, 0.0f, 1.0f);
  if (inv_gamma != 1.0f) v = std::pow(v, inv_gamma);
  return static_cast<unsigned char>(std::lround(v * 255.0f));
}

uint16_t encode16(float v, float inv_gamma) {
  v = std::clamp(v, 0.0f, 1.0f);
  if (inv_gamma != 1.0f) v = std::pow(v, inv_gamma);
  return static_cast<uint16_t>(std::lround(v * 65535.0f));
}

// A one- or three-channel PFM (rows bottom to top; a negative scale means little-endian floats).
std::string encode_pfm(int w, int h, int channels, const float* values) {
  std::ostringstream ss;
  ss << (channels == 3 ? "PF" : "Pf") << "\n" << w << " " << h << "\n-1.0\n";
  std::string out = ss.str();
  const size_t row = size_t(w) * size_t(channels);
  for (int y = h - 1; y >= 0; --y)
    out.append(reinterpret_cast<const char*>(values + size_t(y) * row), row * sizeof(float));
  return out;
}

}  // namespace

bool is_image_path(const std::string& path) {
  const std::string e = lower_extension(path);
  return e == "png" || e == "pfm" || e == "exr";
}

glm::vec3 over_background(const glm::vec4& p, const glm::vec3& bg) { return glm::vec3(p) + (1.0f - p.w) * bg; }

void write_png_rgb(const std::string& path, int w, int h, const std::vector<glm::vec3>& rgb, float gamma) {
  std::vector<uint16_t> samples(size_t(w) * size_t(h) * 3);
  const float inv_gamma = 1.0f / gamma;
  for (size_t i = 0; i < rgb.size(); ++i)
    for (int c = 0; c < 3; ++c) samples[3 * i + size_t(c)] = encode8(rgb[i][c], inv_gamma);
  write_file_atomically(path, detail::encode_png(w, h, 3, 8, samples));
}

std::vector<unsigned char> encode_rgb8(const Image& img, const EncodeOptions& opt) {
  std::vector<unsigned char> bytes(img.pixels.size() * 3);
  const float inv_gamma = 1.0f / opt.gamma;
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const glm::vec3 c = over_background(img.pixels[i], opt.background);
    for (int ch = 0; ch < 3; ++ch) bytes[3 * i + size_t(ch)] = encode8(c[ch], inv_gamma);
  }
  return bytes;
}

std::string encode_image(const Image& img, const EncodeOptions& opt, const std::string& ext) {
  if (ext == "png") {
    if (!(opt.gamma > 0)) throw InputError("--gamma must be positive");
    if (opt.bit_depth != 8 && opt.bit_depth != 16) throw InputError("--bit-depth must be 8 or 16");
    const float inv_gamma = 1.0f / opt.gamma;
    const bool deep = opt.bit_depth == 16;
    auto encode = [&](float v, float g) { return deep ? encode16(v, g) : uint16_t(encode8(v, g)); };
    const int channels = opt.alpha ? 4 : 3;
    std::vector<uint16_t> samples(img.pixels.size() * size_t(channels));
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      const glm::vec4 p = img.pixels[i];
      glm::vec3 c;
      if (opt.alpha) {
        c = p.w > 0 ? glm::vec3(p) / p.w : glm::vec3(0.0f);  // un-premultiply
        samples[4 * i + 3] = encode(p.w, 1.0f);
      } else {
        c = over_background(p, opt.background);
      }
      for (int ch = 0; ch < 3; ++ch) samples[i * size_t(channels) + size_t(ch)] = encode(c[ch], inv_gamma);
    }
    return detail::encode_png(img.width, img.height, channels, opt.bit_depth, samples);
  }
  if (ext == "pfm") {
    std::vector<float> rgb(img.pixels.size() * 3);
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      const glm::vec3 c = over_background(img.pixels[i], opt.background);
      for (int ch = 0; ch < 3; ++ch) rgb[3 * i + size_t(ch)] = c[ch];
    }
    return encode_pfm(img.width, img.height, 3, rgb.data());
  }
  if (ext == "exr") return detail::encode_exr(img, opt.exr_type);
  throw InputError("unknown image format '." + ext + "' (expected .png, .pfm or .exr)");
}

void write_image(const std::string& path, const Image& img, const EncodeOptions& opt) {
  const std::string ext = lower_extension(path);
  if (ext != "png" && ext != "pfm" && ext != "exr")
    throw InputError(path + ": unknown image format '." + ext + "' (expected .png, .pfm or .exr)");
  write_file_atomically(path, encode_image(img, opt, ext));
}

void write_depth_pfm(const std::string& path, const Image& img) {
  if (lower_extension(path) != "pfm") throw InputError(path + ": --depth writes a .pfm (one float channel)");
  if (img.depth.size() != img.pixels.size()) throw Error(kExitInternal, "the render has no depth to write");
  write_file_atomically(path, encode_pfm(img.width, img.height, 1, img.depth.data()));
}

namespace {

// A little-endian PFM of `channels` floats a pixel ("PF": 3, "Pf": 1), rows top first.
std::vector<float> read_pfm_floats(const std::string& path, int channels, int& width, int& height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::string magic;
  double scale = 0;
  in >> magic >> width >> height >> scale;
  in.get();
  const char* expected = channels == 3 ? "PF" : "Pf";
  if (magic != expected || width <= 0 || height <= 0 || width > 65536 || height > 65536 || scale >= 0)
    throw InputError(path + (channels == 3 ? ": not a little-endian colour PFM" : ": not a little-endian one-channel PFM"));
  const size_t row = size_t(width) * size_t(channels);
  std::vector<float> v(row * size_t(height));
  for (int y = height - 1; y >= 0; --y)  // PFM stores the bottom row first
    if (!in.read(reinterpret_cast<char*>(&v[size_t(y) * row]), std::streamsize(row * sizeof(float))))
      throw InputError(path + ": truncated PFM");
  return v;
}

}  // namespace

std::vector<glm::vec3> read_linear_rgb(const std::string& path, int& width, int& height) {
  const std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : std::string();
  if (ext == ".exr" || ext == ".EXR") return read_exr_rgb(path, width, height);
  return read_pfm(path, width, height);
}

std::vector<glm::vec3> read_pfm(const std::string& path, int& width, int& height) {
  const std::vector<float> v = read_pfm_floats(path, 3, width, height);
  std::vector<glm::vec3> rgb(v.size() / 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = {v[3 * i], v[3 * i + 1], v[3 * i + 2]};
  return rgb;
}

std::vector<float> read_pfm_gray(const std::string& path, int& width, int& height) {
  return read_pfm_floats(path, 1, width, height);
}

}  // namespace vr
