// Upload, gradient kernel and max-norm reduction for DeviceVolume.
#include "render/device_volume.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <stdexcept>

#include "cl/launch_shape.h"
#include "render/params.h"
#include "scene/settings.h"
#include "util/error.h"

namespace vr {
namespace {
constexpr size_t kNormGroups = 64;  // partial maxima reduced on the host
std::atomic<unsigned long long> volume_serials{0};
}  // namespace

gpu::VolumeDesc make_volume_desc(const Volume& v) {
  gpu::VolumeDesc d{};
  d.dims = {{v.dims.x, v.dims.y, v.dims.z, 0}};
  d.origin = {{v.origin.x, v.origin.y, v.origin.z, 0.0f}};
  d.spacing = {{v.spacing.x, v.spacing.y, v.spacing.z, 0.0f}};
  for (int a = 0; a < 3; ++a) d.inv_spacing.s[a] = v.dims[a] > 1 ? 1.0f / v.spacing[a] : 0.0f;
  const glm::vec3 lo = v.box_min(), hi = v.box_max();
  d.box_min = {{lo.x, lo.y, lo.z, 0.0f}};
  d.box_max = {{hi.x, hi.y, hi.z, 0.0f}};
  d.max_gradient_norm = 0.0f;
  return d;
}

DeviceVolume::DeviceVolume(const cl::Context& ctx, const Volume& volume, GradientStorage gradients, DensityFetch fetch,
                           size_t norm_local_size, Storage storage, size_t max_buffer_bytes)
    : ctx_(ctx), serial_(++volume_serials), desc_(make_volume_desc(volume)) {
  DeviceVolumePlan plan = plan_device_volume(ctx.device(), volume, {gradients, fetch, storage, max_buffer_bytes});
  fetch_ = plan.fetch;
  gradients_ = plan.gradients;
  dense_bytes_ = plan.dense_bytes;
  planned_brick_bytes_ = plan.planned_brick_bytes;
  brick_layout_ = plan.brick_layout;
  if (plan.storage == Storage::bricks) {
    color_left_out_ = !volume.color.empty();
    build_bricks(volume, std::move(*plan.bricks));
    return;
  }
  upload_dense(volume, plan.image_falls_back);
  const cl::Program program(ctx, {"shared_types.h", "common.cl", "gradient.cl"});
  if (gradients_ == GradientStorage::stored) compute_gradients(program, volume.dims);
  reduce_max_gradient_norm(program, volume.voxel_count(), norm_local_size);
  macro_dims_ = macrocell_dims(volume.dims);
  macro_min_max_ = build_macrocells(density_);
  upload_channels(volume);
}

void DeviceVolume::upload_channels(const Volume& volume) {
  const size_t count = volume.voxel_count();
  for (const Channel& c : volume.channels) {
    if (c.values.size() != count) throw std::logic_error("channel " + c.name + " is not on the density's grid");
    DeviceChannel dc{c.name, cl::Buffer(ctx_, count * sizeof(float), CL_MEM_READ_ONLY, "channel volume"), {}};
    dc.values.write(ctx_, c.values.data(), count * sizeof(float));
    dc.macrocell_min_max = build_macrocells(dc.values);
    channels_.push_back(std::move(dc));
  }
  if (volume.color.empty()) return;
  if (volume.color.size() != count) throw std::logic_error("colour is not on the density's grid");
  // float4 per voxel: the kernels' interpolation reads aligned vectors (vol_interpolate4).
  std::vector<cl_float4> rgb(count);
  for (size_t i = 0; i < count; ++i) rgb[i] = {{volume.color[i].x, volume.color[i].y, volume.color[i].z, 0.0f}};
  color_ = cl::Buffer(ctx_, count * sizeof(cl_float4), CL_MEM_READ_ONLY, "colour volume");
  color_.write(ctx_, rgb.data(), count * sizeof(cl_float4));
}

const DeviceVolume::DeviceChannel* DeviceVolume::channel(const std::string& name) const {
  for (const DeviceChannel& c : channels_)
    if (c.name == name) return &c;
  return nullptr;
}

void DeviceVolume::upload_dense(const Volume& volume, bool image_falls_back) {
  const size_t count = volume.voxel_count();
  density_ = cl::Buffer(ctx_, count * sizeof(float), CL_MEM_READ_ONLY, "density volume");
  if (gradients_ == GradientStorage::stored)
    gradient_density_ = cl::Buffer(ctx_, count * 4 * sizeof(float), CL_MEM_READ_WRITE, "gradient+density volume");
  desc_buffer_ = cl::Buffer(ctx_, sizeof(gpu::VolumeDesc), CL_MEM_READ_ONLY, "volume descriptor");
  cl_event ev = nullptr;
  density_.write(ctx_, volume.density.data(), count * sizeof(float), &ev);
  times_.upload_ms = cl::event_milliseconds(ev);
  if (fetch_ == DensityFetch::image) {
    try {
      density_image_ = cl::Image3D(ctx_, size_t(volume.dims.x), size_t(volume.dims.y), size_t(volume.dims.z),
                                   volume.density.data(), "density image", &ev);
      times_.upload_ms += cl::event_milliseconds(ev);
    } catch (const vr::Error&) {
      // An image asked for is an error; under `automatic` (no CL_R/CL_FLOAT 3-D images, no room,
      // a driver refusing the size) the buffer serves.
      if (!image_falls_back) throw;
      fetch_ = DensityFetch::buffer;
    }
  }
  desc_buffer_.write(ctx_, &desc_, sizeof(desc_));
}

void DeviceVolume::compute_gradients(const cl::Program& program, glm::ivec3 dims) {
  cl::Kernel grad(program, "compute_gradients");
  grad.set_arg(0, density_);
  grad.set_arg(1, desc_buffer_);
  grad.set_arg(2, gradient_density_);
  const size_t global[3] = {size_t(dims.x), size_t(dims.y), size_t(dims.z)};
  cl_event ev = nullptr;
  cl::launch_default(ctx_, grad, 3, global, &ev);
  times_.gradient_ms = cl::event_milliseconds(ev);
}

void DeviceVolume::reduce_max_gradient_norm(const cl::Program& program, size_t count, size_t norm_local_size) {
  // The max norm from the stored gradients, or from the density with the same stencil, in
  // kNormGroups groups of a size the device allows (or the one asked for, cut to what it allows),
  // with one float of local scratch per work-item.
  const bool stored = gradients_ == GradientStorage::stored;
  cl::Kernel norm(program, stored ? "gradient_norm_max" : "gradient_norm_max_density");
  const cl::LaunchLimits limits = cl::query_launch_limits(ctx_, norm);
  const size_t group = norm_local_size > 0
                           ? cl::choose_local_size(limits, {norm_local_size, 1, 1}, sizeof(cl_float))[0]
                           : cl::choose_local_size(limits, cl::default_local_size(limits, 1), sizeof(cl_float))[0];
  norm_local_size_ = group;
  const cl_uint n = cl_uint(count);
  const cl_uint chunk = cl_uint((count + group * kNormGroups - 1) / (group * kNormGroups));
  cl::Buffer partial(ctx_, kNormGroups * sizeof(float), CL_MEM_WRITE_ONLY, "norm partials");
  cl_uint arg = 0;
  if (stored) {
    norm.set_arg(arg++, gradient_density_);
  } else {
    norm.set_arg(arg++, density_);
    norm.set_arg(arg++, desc_buffer_);
  }
  norm.set_arg(arg++, n);
  norm.set_arg(arg++, chunk);
  norm.set_arg(arg++, partial);
  norm.set_local_arg(arg++, group * sizeof(cl_float));
  const size_t nglobal = group * kNormGroups, nlocal = group;
  cl_event ev = nullptr;
  norm.launch(ctx_, 1, &nglobal, &nlocal, &ev);
  times_.norm_ms = cl::event_milliseconds(ev);
  std::vector<float> parts(kNormGroups);
  partial.read(ctx_, parts.data(), parts.size() * sizeof(float));
  desc_.max_gradient_norm = *std::max_element(parts.begin(), parts.end());
  desc_buffer_.write(ctx_, &desc_, sizeof(desc_));
}

std::vector<glm::vec2> DeviceVolume::build_macrocells(const cl::Buffer& values) {
  // Macrocell min/max for empty-space skipping; small, so it is read back and classified on the
  // host per render (the rule depends on the classifier).
  const size_t cells = size_t(macro_dims_.x) * size_t(macro_dims_.y) * size_t(macro_dims_.z);
  cl::Buffer min_max(ctx_, cells * sizeof(cl_float2), CL_MEM_WRITE_ONLY, "macrocells");
  const cl::Program macro_program(ctx_, {"shared_types.h", "common.cl", "macrocell.cl"});
  cl::Kernel build(macro_program, "build_macrocells");
  build.set_arg(0, values);
  build.set_arg(1, desc_buffer_);
  const cl_int4 grid = {{macro_dims_.x, macro_dims_.y, macro_dims_.z, kMacrocellSize}};
  build.set_arg(2, grid);
  build.set_arg(3, min_max);
  const size_t cglobal[3] = {size_t(macro_dims_.x), size_t(macro_dims_.y), size_t(macro_dims_.z)};
  cl_event ev = nullptr;
  cl::launch_default(ctx_, build, 3, cglobal, &ev);
  times_.macrocell_ms += cl::event_milliseconds(ev);
  std::vector<glm::vec2> out(cells);
  min_max.read(ctx_, out.data(), cells * sizeof(cl_float2));
  return out;
}

// One brick layer's build on the device: the density planes it reads, its slots, its norms, the
// two kernels of kernels/bricks.cl, and the layer's slot range.
struct DeviceVolume::BrickSlabs {
  cl::Program program;
  cl::Kernel fill, norm;
  cl::Buffer planes, slots, norms;
  cl_int4 grid;
  std::vector<cl_int> layer_slots;
  std::vector<float> layer_norms;
  std::uint32_t first_slot = 0, last_slot = 0;
};

void DeviceVolume::allocate_bricks(const BrickPlan& plan) {
  const BrickLayout& l = brick_layout_;
  bricks_ = cl::Buffer(ctx_, l.first_buffer_floats() * sizeof(float), CL_MEM_READ_WRITE, "brick storage");
  for (size_t p = 0; p < l.pages; ++p)
    brick_pages_.emplace_back(ctx_, l.page_slots(p, plan.occupied) * l.slot_floats() * sizeof(float),
                              CL_MEM_READ_WRITE, "brick atlas page");
  // The index words (uint bits) and the constant table: a constant's stored gradient is 0.
  std::vector<float> head(l.atlas_offset, 0.0f);
  std::memcpy(head.data(), plan.index.data(), plan.index.size() * sizeof(std::uint32_t));
  for (size_t c = 0; c < plan.constants.size(); ++c)
    head[l.constants_offset + c * size_t(l.words) + size_t(l.words - 1)] = plan.constants[c];
  cl_event ev = nullptr;
  bricks_.write(ctx_, head.data(), head.size() * sizeof(float), &ev);
  times_.upload_ms = cl::event_milliseconds(ev);
  desc_buffer_ = cl::Buffer(ctx_, sizeof(gpu::VolumeDesc), CL_MEM_READ_ONLY, "volume descriptor");
  desc_buffer_.write(ctx_, &desc_, sizeof(desc_));
}

void DeviceVolume::build_bricks(const Volume& volume, BrickPlan plan) {
  storage_ = Storage::bricks;
  brick_grid_ = plan.grid;
  occupied_bricks_ = plan.occupied;
  allocate_bricks(plan);
  // Brick layer bz needs z-planes bz*8-1 .. bz*8+9 (render/bricks.h): at most 11 of them on the
  // device at a time.
  const glm::ivec3 n = volume.dims, g = plan.grid;
  const size_t plane = size_t(n.x) * size_t(n.y), layer = size_t(g.x) * size_t(g.y);
  const int max_planes = std::min(n.z, kBrickSize + 3);
  cl::Program program(ctx_, {"shared_types.h", "common.cl", "bricks.cl"},
                      {{"VR_MODE_STORAGE", std::to_string(VR_STORAGE_BRICKS)},
                       {"VR_MODE_GRADIENTS", std::to_string(mode_define(gradients_))}});
  cl::Kernel fill(program, "fill_brick_slab"), norm(program, "brick_slab_norms");
  BrickSlabs slabs{std::move(program),
                   std::move(fill),
                   std::move(norm),
                   cl::Buffer(ctx_, plane * size_t(max_planes) * sizeof(float), CL_MEM_READ_ONLY, "brick build planes"),
                   cl::Buffer(ctx_, layer * sizeof(cl_int), CL_MEM_READ_ONLY, "brick build slots"),
                   cl::Buffer(ctx_, layer * sizeof(cl_float), CL_MEM_WRITE_ONLY, "brick build norms"),
                   {{g.x, g.y, g.z, 0}},
                   std::vector<cl_int>(layer),
                   std::vector<float>(layer)};
  float max_norm = 0.0f;
  for (int bz = 0; bz < g.z; ++bz) {
    const int z_first = std::max(bz * kBrickSize - 1, 0), z_last = std::min(bz * kBrickSize + kBrickSize + 1, n.z - 1);
    // The layer's slots, and the pages they lie in (one buffer: "page" 0 is the brick buffer).
    slabs.first_slot = kBrickConstant;
    slabs.last_slot = 0;
    for (size_t b = 0; b < layer; ++b) {
      const std::uint32_t e = plan.index[size_t(bz) * layer + b];
      if (e & kBrickConstant) continue;
      slabs.first_slot = std::min(slabs.first_slot, e);
      slabs.last_slot = std::max(slabs.last_slot, e);
    }
    if (slabs.first_slot == kBrickConstant) continue;  // a layer of constants: nothing to store, every gradient 0
    cl_event ev = nullptr;
    slabs.planes.write(ctx_, volume.density.data() + plane * size_t(z_first),
                       plane * size_t(z_last - z_first + 1) * sizeof(float), &ev);
    times_.upload_ms += cl::event_milliseconds(ev);
    for (cl::Kernel* k : {&slabs.fill, &slabs.norm}) {
      k->set_arg(0, slabs.planes);
      k->set_arg(1, desc_buffer_);
      k->set_arg(2, cl_int(z_first));
      k->set_arg(3, cl_int(bz));
      k->set_arg(4, slabs.slots);
      k->set_arg(5, slabs.grid);
    }
    fill_brick_slab(slabs, plan, bz);
    max_norm = std::max(max_norm, brick_slab_norms(slabs, plan, bz));
  }
  desc_.max_gradient_norm = max_norm;
  desc_buffer_.write(ctx_, &desc_, sizeof(desc_));
  // The macrocells are the bricks: their min/max comes with the plan.
  macro_dims_ = g;
  macro_min_max_ = std::move(plan.min_max);
}

void DeviceVolume::fill_brick_slab(BrickSlabs& slabs, const BrickPlan& plan, int bz) {
  const BrickLayout& l = brick_layout_;
  const glm::ivec3 g = plan.grid;
  const size_t layer = size_t(g.x) * size_t(g.y);
  const size_t page_first = l.pages > 0 ? slabs.first_slot >> l.page_shift : 0;
  const size_t page_last = l.pages > 0 ? slabs.last_slot >> l.page_shift : 0;
  for (size_t page = page_first; page <= page_last; ++page) {
    // Slots within this page (-1: constant, or in another page).
    for (size_t b = 0; b < layer; ++b) {
      const std::uint32_t e = plan.index[size_t(bz) * layer + b];
      const bool here = !(e & kBrickConstant) && (l.pages == 0 || (e >> l.page_shift) == page);
      slabs.layer_slots[b] = !here ? -1 : l.pages == 0 ? cl_int(e) : cl_int(e & ((1u << l.page_shift) - 1u));
    }
    slabs.slots.write(ctx_, slabs.layer_slots.data(), layer * sizeof(cl_int));
    slabs.fill.set_arg(6, cl_int(l.pages > 0 ? 0 : l.atlas_offset));
    slabs.fill.set_arg(7, l.pages > 0 ? brick_pages_[page] : bricks_);
    const size_t fill_global[3] = {size_t(g.x) * size_t(l.slot_edge), size_t(g.y) * size_t(l.slot_edge),
                                   size_t(l.slot_edge)};
    cl_event ev = nullptr;
    cl::launch_default(ctx_, slabs.fill, 3, fill_global, &ev);
    times_.gradient_ms += cl::event_milliseconds(ev);
  }
}

float DeviceVolume::brick_slab_norms(BrickSlabs& slabs, const BrickPlan& plan, int bz) {
  // The norms of every non-constant brick of the layer.
  const glm::ivec3 g = plan.grid;
  const size_t layer = size_t(g.x) * size_t(g.y);
  for (size_t b = 0; b < layer; ++b) slabs.layer_slots[b] = plan.index[size_t(bz) * layer + b] & kBrickConstant ? -1 : 0;
  slabs.slots.write(ctx_, slabs.layer_slots.data(), layer * sizeof(cl_int));
  slabs.norm.set_arg(6, slabs.norms);
  const size_t norm_global[2] = {size_t(g.x), size_t(g.y)};
  cl_event ev = nullptr;
  cl::launch_default(ctx_, slabs.norm, 2, norm_global, &ev);
  times_.norm_ms += cl::event_milliseconds(ev);
  slabs.norms.read(ctx_, slabs.layer_norms.data(), layer * sizeof(float));
  float max_norm = 0.0f;
  for (float m : slabs.layer_norms) max_norm = std::max(max_norm, m);
  return max_norm;
}

const cl::Buffer& DeviceVolume::density() const {
  if (storage_ != Storage::dense) throw std::logic_error("DeviceVolume: the volume is stored as bricks, not dense");
  return density_;
}

const cl::Buffer& DeviceVolume::gradient_density() const {
  if (gradients_ != GradientStorage::stored || storage_ != Storage::dense)
    throw std::logic_error("DeviceVolume: no dense stored gradients (computed on the fly, or in bricks)");
  return gradient_density_;
}

size_t DeviceVolume::device_bytes() const {
  if (storage_ == Storage::bricks) {
    size_t bytes = bricks_.bytes();
    for (const cl::Buffer& page : brick_pages_) bytes += page.bytes();
    return bytes;
  }
  size_t channel_bytes = color_.get() ? color_.bytes() : 0;
  for (const DeviceChannel& c : channels_) channel_bytes += c.values.bytes();
  return density_.bytes() * (fetch_ == DensityFetch::image ? 2 : 1) +
         (gradients_ == GradientStorage::stored ? gradient_density_.bytes() : 0) + channel_bytes;
}

std::vector<float> DeviceVolume::download_gradient_density() const {
  const cl::Buffer& packed = gradient_density();
  std::vector<float> out(packed.bytes() / sizeof(float));
  packed.read(ctx_, out.data(), packed.bytes());
  return out;
}

}  // namespace vr
