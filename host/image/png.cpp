// PNG encoding through libpng (8 and 16 bits a channel), into memory.
#include <csetjmp>

#include <png.h>

#include "image/encoders.h"
#include "util/error.h"

namespace vr::detail {
namespace {

void append(png_structp png, png_bytep data, png_size_t size) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), size);
}
void no_flush(png_structp) {}
// libpng reports errors by longjmp back into encode_png; the message goes with the exception.
void on_error(png_structp png, png_const_charp message) {
  *static_cast<std::string*>(png_get_error_ptr(png)) = message;
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

}  // namespace

std::string encode_png(int w, int h, int channels, int bit_depth, const std::vector<uint16_t>& samples) {
  static const int kColourType[] = {PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                    PNG_COLOR_TYPE_RGB_ALPHA};
  const size_t bytes_per_sample = bit_depth == 16 ? 2 : 1;
  const size_t row_bytes = size_t(w) * size_t(channels) * bytes_per_sample;
  // PNG stores 16-bit samples big-endian.
  std::vector<png_byte> rows(row_bytes * size_t(h));
  for (size_t i = 0; i < samples.size(); ++i) {
    if (bytes_per_sample == 2) {
      rows[2 * i] = png_byte(samples[i] >> 8);
      rows[2 * i + 1] = png_byte(samples[i] & 0xff);
    } else {
      rows[i] = png_byte(samples[i]);
    }
  }
  std::vector<png_bytep> row_pointers(static_cast<size_t>(h));
  for (int y = 0; y < h; ++y) row_pointers[size_t(y)] = rows.data() + size_t(y) * row_bytes;

  std::string out, error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, on_error, on_warning);
  if (!png) throw Error(kExitFailure, "PNG encoding failed: out of memory");
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(kExitFailure, "PNG encoding failed: " + error);
  }
  png_set_write_fn(png, &out, append, no_flush);
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), bit_depth, kColourType[channels - 1], PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, row_pointers.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

}  // namespace vr::detail
