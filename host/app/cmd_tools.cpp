// Image tools for checking and presenting renders: `volrender diff` (two PFMs or EXRs) and
// `volrender montage` (a captioned contact sheet of PNGs).
#include <cstdio>
#include <memory>

#include "app/commands.h"
#include "image/compare.h"
#include "image/montage.h"
#include "util/error.h"

namespace vr::app {

void add_diff_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("diff", "Compare two linear RGB images (.pfm, .exr): error metrics and a heat map");
  auto a = std::make_shared<std::string>(), b = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  auto scale = std::make_shared<double>(4.0 / 255.0);
  cmd->add_option("A", *a, "first .pfm or .exr (RGB; an EXR's premultiplied colour is the PFM's over black)")->required();
  cmd->add_option("B", *b, "second .pfm or .exr")->required();
  cmd->add_option("--out", *out, "heat map PNG of |A - B| (max channel)");
  cmd->add_option("--scale", *scale, "difference shown at full scale (red)")->capture_default_str();
  cmd->callback([a, b, out, scale] {
    int wa, ha, wb, hb;
    const auto ia = read_linear_rgb(*a, wa, ha), ib = read_linear_rgb(*b, wb, hb);
    if (wa != wb || ha != hb) throw InputError(*b + ": size differs from " + *a);
    Image A(wa, ha), B(wb, hb);
    for (size_t i = 0; i < ia.size(); ++i) {
      A.pixels[i] = glm::vec4(ia[i], 1.0f);
      B.pixels[i] = glm::vec4(ib[i], 1.0f);
    }
    const ImageDiff d = compare_images(A, B);
    if (!out->empty()) write_diff_heatmap(*out, d, *scale);
    std::printf("max_abs_error: %.9g\nmean_abs_error: %.9g\nfrac_over_1_255: %.9g\n", d.max_abs_error,
                d.mean_color_error, d.frac_over_1_255);  // a PFM has no alpha: the mean of its three channels
  });
}

void add_montage_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("montage", "Arrange PNGs into a captioned contact sheet");
  auto out = std::make_shared<std::string>();
  auto items = std::make_shared<std::vector<std::string>>();
  auto columns = std::make_shared<int>(4);
  auto size = std::make_shared<int>(256);
  cmd->add_option("--out", *out, "output PNG")->required();
  cmd->add_option("--columns", *columns, "tiles per row")->capture_default_str()->check(CLI::Range(1, 64));
  cmd->add_option("--tile-size", *size, "tile width in pixels")->capture_default_str()->check(CLI::Range(8, 4096));
  cmd->add_option("tiles", *items, "FILE.png=caption ...")->required();
  cmd->callback([out, items, columns, size] {
    std::vector<MontageTile> tiles;
    for (const auto& item : *items) {
      const auto eq = item.find('=');
      tiles.push_back({item.substr(0, eq), eq == std::string::npos ? item : item.substr(eq + 1)});
    }
    write_montage(*out, tiles, *columns, *size);
  });
}

}  // namespace vr::app
