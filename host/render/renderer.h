// The OpenCL renderer: builds one ray-march program per combination of modes (compiled in as
// VR_MODE_* defines, render/raymarch_program.h; cached for the renderer's lifetime), and renders
// a DeviceVolume in tiles
// (so one launch never runs for long enough to trip a GPU watchdog, and Ctrl-C stops between
// tiles), reading back premultiplied colour + opacity per pixel.
#pragma once
#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cl/runtime.h"
#include "image/image.h"
#include "render/device_volume.h"
#include "render/leap_code_cache.h"
#include "render/raymarch_program.h"
#include "scene/settings.h"
#include "util/progress.h"

namespace vr {

struct FrameTimes {
  double upload_ms = 0;    // device time of the parameter, TF table and occupancy writes
  double light_volume_ms = 0;  // building the light volume (0 when it was reused)
  // Host wall time of the macrocell occupancy and leap codes (0 when reused: they change with
  // the volume, the classifier and its table only, so this is the cost of a TF edit).
  double leap_codes_ms = 0;
  // Host wall time of the pre-integration table (--preintegrate; 0 when reused: it changes with
  // the TF, dt and the opacity unit distance only).
  double preintegration_ms = 0;
  double kernel_ms = 0;    // sum of the tile launches' device times
  double readback_ms = 0;  // device time of the image and sample-count reads
  int tiles = 0;
  // Samples the kernel processed (counted per pixel on the device): primary ray samples
  // visited, and shadow-ray samples.
  unsigned long long primary_samples = 0, shadow_samples = 0;
};

class DeviceRenderer {
 public:
  explicit DeviceRenderer(const cl::Context& ctx);

  // Tile side in pixels (default 256) and the work-group shape: by default chosen for the
  // kernel on the device (cl/launch_shape.h: 8x8 on PoCL), else the one set here, cut to what
  // the device allows (0, 0: back to the default).
  void set_tile_size(int pixels) { tile_ = pixels; }
  void set_local_size(size_t x, size_t y) { local_ = {x, y}; }
  // The shape the last render launched with, and its kernel's CL_KERNEL_WORK_GROUP_SIZE.
  std::array<size_t, 2> last_local_size() const { return last_local_; }
  size_t last_kernel_work_group_size() const { return last_kernel_work_group_; }
  // The progress line (util/progress.h) for renders of more than this many tiles (0: never),
  // shown per `mode` (by default when stderr is a terminal).
  void set_progress_threshold(int tiles) { progress_threshold_ = tiles; }
  void set_progress_mode(ProgressMode mode) { progress_mode_ = mode; }

  Image render(const DeviceVolume& volume, const RenderSettings& settings, const Camera& camera);
  const FrameTimes& last_times() const { return times_; }
  // Sort-last bricks (settings.brick) with a projection blend: render() gives each pixel's raw
  // (value, samples, 0, 0); once the processes have combined theirs (max, min or sums), this
  // classifies them in place with the kernel code that classifies one process's projection.
  void classify_projection(const DeviceVolume& volume, Image& raw, const RenderSettings& settings, const Camera& camera);
  // Ray-march programs compiled so far (one per combination of modes; the Python module's tests
  // check that a loop of renders reuses them).
  size_t program_count() const { return programs_.size(); }

 private:
  struct CompiledModes {
    cl::Program program;
    cl::Kernel kernel;
    std::unique_ptr<cl::Kernel> classify;  // classify_projection (bricks), made when first used
  };
  // What a frame computes on the host before anything reaches the device.
  struct FrameInputs {
    gpu::RenderParams params;
    std::vector<glm::vec4> lut;  // the device TF table (render/lut.h)
    bool skipping = false;       // empty-space skipping (composite only: projections need every sample)
  };
  CompiledModes& program_for(const RenderSettings& settings, const Camera& camera, const DeviceVolume& volume);
  // The steps of render(), in order.
  FrameInputs frame_inputs(const DeviceVolume& volume, const RenderSettings& settings, const Camera& camera) const;
  RenderImageArgs upload_frame(const DeviceVolume& volume, const RenderSettings& settings, const FrameInputs& in,
                               size_t pixels);
  void launch_tiles(const cl::Kernel& kernel, int width, int height);
  Image read_back(int width, int height, bool depth);
  // The --preintegrate table, rebuilt only when the TF (its device table `lut`), dt or the
  // opacity unit distance change.
  const cl::Buffer& preintegration_table(const RenderSettings& settings, const std::vector<glm::vec4>& lut);
  // The light transmittance grid for --shadows volume, rebuilt only when its inputs change.
  const cl::Buffer& light_volume(const DeviceVolume& volume, const RenderSettings& settings,
                                 const gpu::RenderParams& params);
  // `buffer` when it has `bytes` already, else a new one (per-frame buffers are kept from frame
  // to frame: fresh allocations each frame cost page faults in the kernel and the readback).
  cl::Buffer& reuse(cl::Buffer& buffer, size_t bytes, cl_mem_flags flags, const char* what);

  const cl::Context& ctx_;
  std::map<std::string, std::unique_ptr<CompiledModes>> programs_;  // by ProgramDefines::key()
  std::unique_ptr<CompiledModes> light_builder_;
  std::string light_builder_key_;
  cl::Buffer light_volume_;
  std::string light_volume_key_;
  LeapCodeCache leap_codes_;
  cl::Buffer preint_table_;
  std::vector<glm::vec4> preint_lut_;  // what the table was made from
  float preint_dt_ = 0, preint_unit_ = 0;
  cl::Buffer params_buffer_, image_buffer_, count_buffer_, lut_buffer_, dummy_light_buffer_, depth_buffer_;
  std::vector<cl_uint2> counts_;
  int tile_ = 256;
  std::array<size_t, 2> local_{0, 0}, last_local_{0, 0};
  size_t last_kernel_work_group_ = 0;
  int progress_threshold_ = 16;
  ProgressMode progress_mode_ = ProgressMode::automatic;
  FrameTimes times_;
};

}  // namespace vr
