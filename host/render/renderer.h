// The OpenCL renderer: builds the ray-march program once, and renders a DeviceVolume in tiles
// (so one launch never runs for long enough to trip a GPU watchdog, and Ctrl-C stops between
// tiles), reading back premultiplied colour + opacity per pixel.
#pragma once
#include <array>

#include "cl/runtime.h"
#include "image/image.h"
#include "render/device_volume.h"
#include "render/settings.h"

namespace vr {

struct FrameTimes {
  double kernel_ms = 0;    // sum of the tile launches' device times
  double readback_ms = 0;  // device time of the image read
  int tiles = 0;
};

class DeviceRenderer {
 public:
  explicit DeviceRenderer(const cl::Context& ctx);

  // Tile side in pixels (default 256) and the work-group shape (default 8x8).
  void set_tile_size(int pixels) { tile_ = pixels; }
  void set_local_size(size_t x, size_t y) { local_ = {x, y}; }
  // Progress on stderr for renders of more than this many tiles (0: never).
  void set_progress_threshold(int tiles) { progress_threshold_ = tiles; }

  Image render(const DeviceVolume& volume, const RenderSettings& settings, const Camera& camera);
  const FrameTimes& last_times() const { return times_; }

 private:
  const cl::Context& ctx_;
  cl::Program program_;
  cl::Kernel kernel_;
  int tile_ = 256;
  std::array<size_t, 2> local_{8, 8};
  int progress_threshold_ = 16;
  FrameTimes times_;
};

}  // namespace vr
