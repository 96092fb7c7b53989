// The macrocell leap codes of empty-space skipping (render/macrocells.h) on the device, kept
// from frame to frame: they depend on the volume, whether skipping is on, the classifier and its
// table (media: its emitting channel) only (and --preintegrate, which widens the density range a cell's segments can reach), so
// a camera move reuses them and a TF edit rebuilds them.
#pragma once
#include <string>
#include <vector>

#include <glm/vec4.hpp>

#include "cl/runtime.h"
#include "render/device_volume.h"
#include "scene/settings.h"

namespace vr {

class LeapCodeCache {
 public:
  // What a rebuild cost: host wall time of the codes, device time of their upload (0 on reuse).
  struct Cost {
    double host_ms = 0, upload_ms = 0;
  };
  // The codes for this frame (one unused byte without skipping: the kernel takes a buffer).
  // `lut` is the frame's device TF table.
  const cl::Buffer& codes(const cl::Context& ctx, const DeviceVolume& volume, const RenderSettings& settings,
                          bool skipping, const std::vector<glm::vec4>& lut, Cost* cost);

 private:
  cl::Buffer buffer_;
  unsigned long long volume_ = 0;
  bool skipping_ = false, preintegrate_ = false;
  Classifier classifier_ = Classifier::report;
  std::vector<glm::vec4> lut_;  // only for the tf classifier
  std::string emission_;        // media: the emitting channel and the value above which it emits
  float emission_lo_ = 0.0f;
};

}  // namespace vr
