// Contact sheet: reads PNGs with stb_image, draws captions with stb_easy_font's quads.
#include "image/montage.h"

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "image/image.h"
#include "util/error.h"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#endif
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb_image.h>
#include <stb_easy_font.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace vr {
namespace {

constexpr int kCaptionHeight = 22;
constexpr int kGap = 6;

// Fills the quads stb_easy_font emits for `text` at (x, y), scaled by `scale`.
void draw_text(std::vector<glm::vec3>& rgb, int width, int height, int x0, int y0, const std::string& text, int scale) {
  static char buffer[60000];
  const int quads = stb_easy_font_print(0, 0, const_cast<char*>(text.c_str()), nullptr, buffer, sizeof(buffer));
  const float* v = reinterpret_cast<const float*>(buffer);  // 4 vertices x (x, y, z, rgba) per quad
  for (int q = 0; q < quads; ++q) {
    const float* quad = v + q * 16;
    const int qx0 = int(quad[0]), qy0 = int(quad[1]), qx1 = int(quad[8]), qy1 = int(quad[9]);
    for (int y = qy0 * scale; y < qy1 * scale; ++y)
      for (int x = qx0 * scale; x < qx1 * scale; ++x) {
        const int px = x0 + x, py = y0 + y;
        if (px >= 0 && py >= 0 && px < width && py < height) rgb[size_t(py) * size_t(width) + size_t(px)] = glm::vec3(1.0f);
      }
  }
}

}  // namespace

void write_montage(const std::string& out, const std::vector<MontageTile>& tiles, int columns, int tile_size) {
  if (tiles.empty() || columns < 1 || tile_size < 8) throw InputError("montage: nothing to arrange");
  struct Loaded {
    int w, h;
    std::vector<unsigned char> rgb;
  };
  std::vector<Loaded> images;
  int tile_h = 0;
  for (const auto& t : tiles) {
    int w = 0, h = 0, n = 0;
    unsigned char* data = stbi_load(t.path.c_str(), &w, &h, &n, 3);
    if (!data) throw InputError(t.path + ": cannot read PNG (" + stbi_failure_reason() + ")");
    images.push_back({w, h, std::vector<unsigned char>(data, data + size_t(w) * size_t(h) * 3)});
    stbi_image_free(data);
    tile_h = std::max(tile_h, int(std::lround(double(h) * tile_size / w)));
  }
  columns = std::min(columns, int(tiles.size()));  // no empty columns beside a short row
  const int rows = (int(tiles.size()) + columns - 1) / columns;
  const int cell_w = tile_size + kGap, cell_h = tile_h + kCaptionHeight + kGap;
  const int W = columns * cell_w + kGap, H = rows * cell_h + kGap;
  std::vector<glm::vec3> rgb(size_t(W) * size_t(H), glm::vec3(0.12f));
  for (size_t i = 0; i < images.size(); ++i) {
    const int cx = kGap + int(i % size_t(columns)) * cell_w, cy = kGap + int(i / size_t(columns)) * cell_h;
    const Loaded& im = images[i];
    const int th = int(std::lround(double(im.h) * tile_size / im.w));
    for (int y = 0; y < th; ++y)
      for (int x = 0; x < tile_size; ++x) {
        const int sx = std::min(im.w - 1, x * im.w / tile_size), sy = std::min(im.h - 1, y * im.h / th);
        const unsigned char* p = &im.rgb[(size_t(sy) * size_t(im.w) + size_t(sx)) * 3];
        // Stored values are already display-encoded: write them back unchanged (gamma 1).
        rgb[size_t(cy + y) * size_t(W) + size_t(cx + x)] = glm::vec3(p[0], p[1], p[2]) / 255.0f;
      }
    draw_text(rgb, W, H, cx + 2, cy + tile_h + 4, tiles[i].caption, 2);
  }
  write_png_rgb(out, W, H, rgb, 1.0f);
}

}  // namespace vr
