// Leap codes rebuilt only when what they are made of changes (leap_code_cache.h).
#include "render/leap_code_cache.h"

#include <chrono>
#include <cmath>

#include "render/lut.h"
#include "render/macrocells.h"

namespace vr {
namespace {

// Occupancy flag per macrocell for the current classifier: 0 = no sample inside can contribute.
std::vector<cl_uchar> macrocell_occupancy(const DeviceVolume& volume, const RenderSettings& s,
                                          const std::vector<glm::vec4>& lut) {
  const auto& mm = volume.macrocell_min_max();
  std::vector<cl_uchar> occ(mm.size());
  // --preintegrate: a segment's lookup mixes the table entries around its two densities, whose
  // ramps reach up to one table step beyond them (kernels/preintegrate.cl): the range is widened
  // to the table's steps around it.
  const float steps = float(VR_PREINT_SIZE - 1);
  // Media: a cell attenuates where its density is > 0 and emits where its channel exceeds the
  // emission range's low end (t > 0).
  const DeviceVolume::DeviceChannel* emission =
      s.classifier == Classifier::media && !s.media.emission.empty() ? volume.channel(s.media.emission) : nullptr;
  for (size_t i = 0; i < mm.size(); ++i) {
    // Every sample in a cell (trilinear or nearest) takes a value within the cell's [min, max].
    float lo = mm[i].x, hi = mm[i].y;
    if (s.preintegrate) lo = std::floor(lo * steps) / steps, hi = std::ceil(hi * steps) / steps;
    bool contributes = s.classifier == Classifier::tf ? lut_max_alpha(lut, lo, hi) > 0.0f
                                                      : mm[i].y > 0.0f;  // report and media: density > 0
    if (emission && emission->macrocell_min_max[i].y > s.media.emission_range.x) contributes = true;
    occ[i] = contributes ? 1 : 0;
  }
  return occ;
}

}  // namespace

const cl::Buffer& LeapCodeCache::codes(const cl::Context& ctx, const DeviceVolume& volume,
                                       const RenderSettings& settings, bool skipping,
                                       const std::vector<glm::vec4>& lut, Cost* cost) {
  const bool tf = settings.classifier == Classifier::tf, media = settings.classifier == Classifier::media;
  const std::string emission = media ? settings.media.emission : std::string();
  const float emission_lo = media ? settings.media.emission_range.x : 0.0f;
  if (buffer_.get() && skipping_ == skipping && volume_ == volume.serial() && classifier_ == settings.classifier &&
      (!tf || lut_ == lut) && preintegrate_ == settings.preintegrate && emission_ == emission &&
      emission_lo_ == emission_lo)
    return buffer_;
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<cl_uchar> codes =
      skipping ? macrocell_leap_codes(macrocell_occupancy(volume, settings, lut), volume.macrocell_grid())
               : std::vector<cl_uchar>(1, 0);
  if (cost) cost->host_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  buffer_ = cl::Buffer(ctx, codes.size(), CL_MEM_READ_ONLY, "macrocell leap codes");
  cl_event ev = nullptr;
  buffer_.write(ctx, codes.data(), codes.size(), &ev);
  if (cost) cost->upload_ms = cl::event_milliseconds(ev);
  skipping_ = skipping;
  volume_ = volume.serial();
  classifier_ = settings.classifier;
  emission_ = emission;
  emission_lo_ = emission_lo;
  preintegrate_ = settings.preintegrate;
  lut_ = tf ? lut : std::vector<glm::vec4>{};
  return buffer_;
}

}  // namespace vr
