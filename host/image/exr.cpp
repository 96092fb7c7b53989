// OpenEXR encoding through the library's C++ API (scan lines, ZIP compression), into memory.
#include <algorithm>
#include <cstring>

#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfRgbaFile.h>

#include "image/encoders.h"
#include "util/error.h"

namespace vr::detail {
namespace {

// An OpenEXR output stream into a string, so the finished file goes through
// write_file_atomically like every other output.
class MemoryStream : public Imf::OStream {
 public:
  MemoryStream() : Imf::OStream("memory") {}
  void write(const char c[], int n) override {
    const size_t end = pos_ + size_t(n);
    if (end > bytes_.size()) bytes_.resize(end);
    std::memcpy(&bytes_[pos_], c, size_t(n));
    pos_ = end;
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = size_t(pos); }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
  size_t pos_ = 0;
};

}  // namespace

std::string encode_exr(const Image& img, ExrType type) {
  const size_t n = img.pixels.size();
  const bool has_depth = !img.depth.empty();
  Imf::Header header(img.width, img.height);
  const Imf::PixelType colour = type == ExrType::half ? Imf::HALF : Imf::FLOAT;
  for (const char* c : {"R", "G", "B", "A"}) header.channels().insert(c, Imf::Channel(colour));
  if (has_depth) header.channels().insert("Z", Imf::Channel(Imf::FLOAT));

  Imf::FrameBuffer fb;
  std::vector<Imath::half> halves;
  const size_t row = size_t(img.width);
  if (type == ExrType::half) {
    halves.resize(4 * n);
    for (size_t i = 0; i < n; ++i)
      for (int c = 0; c < 4; ++c) halves[4 * i + size_t(c)] = Imath::half(img.pixels[i][c]);
    for (int c = 0; c < 4; ++c)
      fb.insert(std::string(1, "RGBA"[c]), Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halves.data() + c),
                                                      4 * sizeof(Imath::half), 4 * sizeof(Imath::half) * row));
  } else {
    // The image's own float4 pixels (premultiplied colour, opacity) are the channels.
    auto* base = const_cast<char*>(reinterpret_cast<const char*>(img.pixels.data()));
    for (int c = 0; c < 4; ++c)
      fb.insert(std::string(1, "RGBA"[c]),
                Imf::Slice(Imf::FLOAT, base + size_t(c) * sizeof(float), sizeof(glm::vec4), sizeof(glm::vec4) * row));
  }
  if (has_depth)
    fb.insert("Z", Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(img.depth.data())),
                              sizeof(float), sizeof(float) * row));
  MemoryStream stream;
  try {
    Imf::OutputFile file(stream, header, 1);
    file.setFrameBuffer(fb);
    file.writePixels(img.height);
  } catch (const std::exception& e) {
    throw Error(kExitInternal, std::string("EXR encoding failed: ") + e.what());
  }
  return stream.take();
}

}  // namespace vr::detail

namespace vr {

std::vector<glm::vec3> read_exr_rgb(const std::string& path, int& width, int& height) {
  try {
    Imf::RgbaInputFile file(path.c_str());
    const Imath::Box2i w = file.dataWindow();
    width = w.max.x - w.min.x + 1;
    height = w.max.y - w.min.y + 1;
    if (width <= 0 || height <= 0 || size_t(width) * size_t(height) > (size_t(1) << 28))
      throw InputError(path + ": EXR of impossible size");
    std::vector<Imf::Rgba> px(size_t(width) * size_t(height));
    file.setFrameBuffer(px.data() - w.min.x - size_t(w.min.y) * size_t(width), 1, size_t(width));
    file.readPixels(w.min.y, w.max.y);
    std::vector<glm::vec3> rgb(px.size());
    for (size_t i = 0; i < px.size(); ++i) rgb[i] = {float(px[i].r), float(px[i].g), float(px[i].b)};
    return rgb;
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path + ": not a readable EXR (" + e.what() + ")");
  }
}

}  // namespace vr
