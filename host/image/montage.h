// Contact sheets: PNG tiles in a grid with a caption under each, for the figure set.
#pragma once
#include <string>
#include <vector>

namespace vr {

struct MontageTile {
  std::string path;     // PNG to read
  std::string caption;  // drawn under the tile
};

// Writes a grid of `columns` tiles, each scaled to `tile_size` pixels wide (nearest neighbour).
// Throws InputError when an input cannot be read.
void write_montage(const std::string& out, const std::vector<MontageTile>& tiles, int columns, int tile_size);

}  // namespace vr
