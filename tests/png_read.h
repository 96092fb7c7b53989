// Reads PNGs through libpng's classic API for the output tests: samples as stored, 8 or 16 bits.
#pragma once
#include <cstdint>
#include <cstdio>
#include <csetjmp>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <png.h>

namespace vr::test {

struct Png {
  int width = 0, height = 0, bit_depth = 0, channels = 0;
  std::vector<uint16_t> samples;  // row-major, interleaved
};

// Reads any 8/16-bit gray/RGB(A) PNG through libpng's classic API, samples as stored.
inline Png read_png(const std::string& path) {
  Png out;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  REQUIRE(f);
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    FAIL("libpng could not read " << path);
  }
  png_init_io(png, f);
  png_read_info(png, info);
  out.width = int(png_get_image_width(png, info));
  out.height = int(png_get_image_height(png, info));
  out.bit_depth = png_get_bit_depth(png, info);
  out.channels = png_get_channels(png, info);
  const size_t row_bytes = png_get_rowbytes(png, info);
  std::vector<png_byte> rows(row_bytes * size_t(out.height));
  std::vector<png_bytep> pointers;
  for (int y = 0; y < out.height; ++y) pointers.push_back(rows.data() + size_t(y) * row_bytes);
  png_read_image(png, pointers.data());
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  const size_t n = size_t(out.width) * size_t(out.height) * size_t(out.channels);
  for (size_t i = 0; i < n; ++i)
    out.samples.push_back(out.bit_depth == 16 ? uint16_t(rows[2 * i] << 8 | rows[2 * i + 1]) : rows[i]);
  return out;
}

}  // namespace vr::test
