// Named colormap presets (`--colormap`) with their published values, and their evaluation.
// The tables are generated from matplotlib's data by scripts/gen_colormaps.py into
// colormap_tables.cpp; this header is the interface (tinycolormap-like: interface, then data).
#pragma once
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

namespace vr {

// A colormap is a piecewise-linear curve x in [0,1] -> RGB through `size` control points.
// Colours are the published sRGB-encoded display values, exactly as the sources give them;
// converting them to the renderer's linear RGB is the transfer function's job, not this one's.
struct Colormap {
  std::string_view name;
  std::string_view source;  // where the values come from (see docs/transfer-functions.md)
  const float (*rgb)[3];    // `size` entries
  const float* x;           // control-point positions, increasing; nullptr: a uniform table,
                            // entry i at x = i/(size-1)
  std::size_t size;         // >= 2

  float position(std::size_t i) const noexcept {
    return x ? x[i] : static_cast<float>(i) / static_cast<float>(size - 1);
  }
  glm::vec3 color(std::size_t i) const noexcept { return {rgb[i][0], rgb[i][1], rgb[i][2]}; }
};

// Every preset, in the order the issue lists them (and `--help` should show them).
inline constexpr std::array<std::string_view, 8> kColormapNames = {
    "jet", "viridis", "magma", "inferno", "plasma", "turbo", "gray", "coolwarm"};

// "jet|viridis|...": kColormapNames joined by `separator`, for help texts and error messages.
std::string colormap_names_joined(std::string_view separator);

// The preset called `name` (exact, lower case), or nullopt. The returned view points into
// static tables, so it stays valid for the whole program.
std::optional<Colormap> find_colormap(std::string_view name) noexcept;

// The colour at x: x is clamped to [0,1], then interpolated linearly between the two
// neighbouring control points (for a 256-entry table, between entries floor(x*255) and the
// next one), so sample_colormap(map, i/255.0f) is table entry i. NaN samples as x = 0, i.e.
// the first entry. matplotlib's ListedColormap does not interpolate (it returns entry
// floor(x*256)); the two agree at every x = i/255 and differ by less than one table step between.
glm::vec3 sample_colormap(const Colormap& map, float x) noexcept;

}  // namespace vr
