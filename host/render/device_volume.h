// A volume resident on an OpenCL device: the density buffer (or the brick buffer), the packed
// gradient+density buffer built by the gradient kernel, the max gradient norm from the device
// reduction and the macrocells' density ranges. Its layout is planned first
// (render/volume_plan.h), then carried out one preprocessing kernel at a time.
#pragma once
#include <memory>
#include <vector>

#include "cl/runtime.h"
#include "kernels/shared_types.h"
#include "render/bricks.h"
#include "render/volume_plan.h"
#include "scene/settings.h"
#include "volume/volume.h"

namespace vr {

// Fills the layout struct the kernels read (max_gradient_norm left 0).
gpu::VolumeDesc make_volume_desc(const Volume& volume);

// Per-kernel device times of the last upload, in milliseconds.
struct PreprocessTimes {
  double upload_ms = 0, gradient_ms = 0, norm_ms = 0, macrocell_ms = 0;
};

class DeviceVolume {
 public:
  // An `image` fetch the device cannot provide throws DeviceLimitError; `automatic` then falls
  // back to the buffer. `norm_local_size`: the max-norm reduction's work-group size (0: chosen
  // from the device, cl/launch_shape.h; else this, cut to what the device allows; for tests).
  // `storage`: dense buffers (the default here, so that code that reads the dense buffers
  // back gets them), or bricks (render/bricks.h; `automatic` resolves per resolve_storage). Bricks with an `image` fetch asked for are an InputError; with an
  // `automatic` fetch they read the buffer.
  // `max_buffer_bytes`: the largest buffer to allocate (0: the device's largest allocation); a
  // brick atlas beyond it is split into pages (render/bricks.h). Smaller values are for tests.
  DeviceVolume(const cl::Context& ctx, const Volume& volume, GradientStorage gradients = GradientStorage::automatic,
               DensityFetch fetch = DensityFetch::automatic, size_t norm_local_size = 0,
               Storage storage = Storage::dense, size_t max_buffer_bytes = 0);

  const gpu::VolumeDesc& desc() const { return desc_; }
  float max_gradient_norm() const { return desc_.max_gradient_norm; }
  // The dense density buffer; only with Storage::dense.
  const cl::Buffer& density() const;
  Storage storage() const { return storage_; }
  // What the kernels' `density` argument takes: the density buffer, or the brick buffer
  // (index words, constants, atlas: kernels/common.cl).
  const cl::Buffer& volume_buffer() const { return storage_ == Storage::bricks ? bricks_ : density_; }
  // The brick atlas pages when it is split (brick_layout().pages of them; empty otherwise).
  const std::vector<cl::Buffer>& brick_pages() const { return brick_pages_; }
  // Bricks per axis and the brick buffer's layout (Storage::bricks only; RenderParams carries them).
  glm::ivec3 brick_grid() const { return brick_grid_; }
  const BrickLayout& brick_layout() const { return brick_layout_; }
  // Bricks that are not constant (atlas slots), and all bricks.
  size_t occupied_bricks() const { return occupied_bricks_; }
  size_t brick_count() const { return size_t(brick_grid_.x) * size_t(brick_grid_.y) * size_t(brick_grid_.z); }
  // The device bytes of the other layout too (for `info` and `bench`): dense, and bricks when
  // they were planned (0 when `dense` was asked for and they never were).
  size_t dense_bytes() const { return dense_bytes_; }
  size_t planned_brick_bytes() const { return planned_brick_bytes_; }
  // Unique per DeviceVolume of the process (never reused, unlike an address): caches key on it.
  unsigned long long serial() const { return serial_; }
  GradientStorage gradient_storage() const { return gradients_; }
  DensityFetch density_fetch() const { return fetch_; }
  // The densities as a 3-D image; only with DensityFetch::image.
  const cl::Image3D& density_image() const { return density_image_; }
  // The packed (gx, gy, gz, density) buffer; only with GradientStorage::stored.
  const cl::Buffer& gradient_density() const;
  const PreprocessTimes& times() const { return times_; }
  // The work-group size the max-norm reduction ran with.
  size_t norm_local_size() const { return norm_local_size_; }
  // Min and max density per macrocell (built on the device), x-fastest over macrocell_dims().
  const std::vector<glm::vec2>& macrocell_min_max() const { return macro_min_max_; }
  glm::ivec3 macrocell_grid() const { return macro_dims_; }
  // The volume's channels and colour (Volume::channels, Volume::color), with dense storage only
  // (bricks carry the density alone: volume_plan.h keeps a volume with channels dense unless
  // bricks are asked for). A channel's min and max per macrocell let empty-space skipping see
  // emission.
  struct DeviceChannel {
    std::string name;
    cl::Buffer values;
    std::vector<glm::vec2> macrocell_min_max;
  };
  // The channel of that name on the device, or nullptr (none such, or brick storage).
  const DeviceChannel* channel(const std::string& name) const;
  // The colour as float4 per voxel; empty (no buffer) without one or with bricks.
  const cl::Buffer& color() const { return color_; }
  // Whether the volume had a colour that brick storage left on the host.
  bool color_left_out() const { return color_left_out_; }
  // Device memory of the volume's buffers in bytes.
  size_t device_bytes() const;
  // Reads the packed (gx, gy, gz, density) buffer back (stored gradients only).
  std::vector<float> download_gradient_density() const;

 private:
  const cl::Context& ctx_;
  unsigned long long serial_;
  gpu::VolumeDesc desc_{};
  DensityFetch fetch_ = DensityFetch::buffer;  // (before gradients_: its resolution depends on it)
  GradientStorage gradients_ = GradientStorage::stored;
  Storage storage_ = Storage::dense;
  glm::ivec3 brick_grid_{0};
  BrickLayout brick_layout_;
  size_t occupied_bricks_ = 0, dense_bytes_ = 0, planned_brick_bytes_ = 0;
  cl::Buffer bricks_;
  std::vector<cl::Buffer> brick_pages_;
  // The steps of the constructor: dense upload and the preprocessing kernels, one function a
  // kernel (kernels/gradient.cl, macrocell.cl), or the brick buffer from `plan` a slab at a
  // time (kernels/bricks.cl), which also sets the max norm.
  void upload_dense(const Volume& volume, bool image_falls_back);
  void compute_gradients(const cl::Program& program, glm::ivec3 dims);
  void reduce_max_gradient_norm(const cl::Program& program, size_t voxels, size_t local_size);
  // Min and max of `values` (a float buffer on the volume's grid) per macrocell.
  std::vector<glm::vec2> build_macrocells(const cl::Buffer& values);
  void upload_channels(const Volume& volume);
  void build_bricks(const Volume& volume, BrickPlan plan);
  struct BrickSlabs;  // the device buffers of one layer's build (device_volume.cpp)
  void allocate_bricks(const BrickPlan& plan);
  void fill_brick_slab(BrickSlabs& slabs, const BrickPlan& plan, int bz);
  float brick_slab_norms(BrickSlabs& slabs, const BrickPlan& plan, int bz);
  cl::Image3D density_image_;
  cl::Buffer density_, gradient_density_, desc_buffer_;
  PreprocessTimes times_;
  size_t norm_local_size_ = 0;
  glm::ivec3 macro_dims_{1};
  std::vector<glm::vec2> macro_min_max_;
  std::vector<DeviceChannel> channels_;
  cl::Buffer color_;
  bool color_left_out_ = false;
};

}  // namespace vr
