// PNG (stb_image_write) and PFM encoders, atomic file replacement.
#include "image/image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "util/error.h"

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#endif
#include <stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace vr {
namespace {

std::string lower_extension(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

unsigned char encode8(float v, float inv_gamma) {
  v = std::clamp(v, 0.0f, 1.0f);
  if (inv_gamma != 1.0f) v = std::pow(v, inv_gamma);
  return static_cast<unsigned char>(std::lround(v * 255.0f));
}

void append_to_string(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), size_t(size));
}

std::string encode_png(int w, int h, int channels, const std::vector<unsigned char>& bytes) {
  std::string out;
  if (!stbi_write_png_to_func(append_to_string, &out, w, h, channels, bytes.data(), w * channels))
    throw Error(kExitInternal, "PNG encoding failed");
  return out;
}

}  // namespace

glm::vec3 over_background(const glm::vec4& p, const glm::vec3& bg) { return glm::vec3(p) + (1.0f - p.w) * bg; }

void write_file_atomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write output file (is the folder there and writable?)");
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError(path + ": write failed (disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot move the finished file into place");
  }
}

void write_png_rgb(const std::string& path, int w, int h, const std::vector<glm::vec3>& rgb, float gamma) {
  std::vector<unsigned char> bytes(size_t(w) * size_t(h) * 3);
  const float inv_gamma = 1.0f / gamma;
  for (size_t i = 0; i < rgb.size(); ++i)
    for (int c = 0; c < 3; ++c) bytes[3 * i + size_t(c)] = encode8(rgb[i][c], inv_gamma);
  write_file_atomically(path, encode_png(w, h, 3, bytes));
}

void write_image(const std::string& path, const Image& img, const EncodeOptions& opt) {
  const std::string ext = lower_extension(path);
  if (ext == "png") {
    if (!(opt.gamma > 0)) throw InputError("--gamma must be positive");
    const float inv_gamma = 1.0f / opt.gamma;
    const int channels = opt.alpha ? 4 : 3;
    std::vector<unsigned char> bytes(img.pixels.size() * size_t(channels));
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      const glm::vec4 p = img.pixels[i];
      glm::vec3 c;
      if (opt.alpha) {
        c = p.w > 0 ? glm::vec3(p) / p.w : glm::vec3(0.0f);  // un-premultiply
        bytes[4 * i + 3] = encode8(p.w, 1.0f);
      } else {
        c = over_background(p, opt.background);
      }
      for (int ch = 0; ch < 3; ++ch) bytes[i * size_t(channels) + size_t(ch)] = encode8(c[ch], inv_gamma);
    }
    write_file_atomically(path, encode_png(img.width, img.height, channels, bytes));
  } else if (ext == "pfm") {
    // PFM stores rows bottom to top; a negative scale means little-endian floats.
    std::ostringstream ss;
    ss << "PF\n" << img.width << " " << img.height << "\n-1.0\n";
    std::string out = ss.str();
    std::vector<float> row(size_t(img.width) * 3);
    for (int y = img.height - 1; y >= 0; --y) {
      for (int x = 0; x < img.width; ++x) {
        const glm::vec3 c = over_background(img.at(x, y), opt.background);
        for (int ch = 0; ch < 3; ++ch) row[size_t(x) * 3 + size_t(ch)] = c[ch];
      }
      out.append(reinterpret_cast<const char*>(row.data()), row.size() * sizeof(float));
    }
    write_file_atomically(path, out);
  } else {
    throw InputError(path + ": unknown image format '." + ext + "' (expected .png or .pfm)");
  }
}

std::vector<glm::vec3> read_pfm(const std::string& path, int& width, int& height) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  std::string magic;
  double scale = 0;
  in >> magic >> width >> height >> scale;
  in.get();
  if (magic != "PF" || width <= 0 || height <= 0 || width > 65536 || height > 65536 || scale >= 0)
    throw InputError(path + ": not a little-endian colour PFM");
  std::vector<glm::vec3> rgb(size_t(width) * size_t(height));
  for (int y = height - 1; y >= 0; --y)
    if (!in.read(reinterpret_cast<char*>(&rgb[size_t(y) * size_t(width)]), std::streamsize(size_t(width) * 12)))
      throw InputError(path + ": truncated PFM");
  return rgb;
}

}  // namespace vr
