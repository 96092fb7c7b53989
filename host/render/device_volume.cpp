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

GradientStorage resolve_gradient_storage(GradientStorage requested, const cl::DeviceInfo& device, size_t voxels,
                                         size_t other_bytes_per_voxel) {
  if (requested != GradientStorage::automatic) return requested;
  const double packed = double(voxels) * 4.0 * sizeof(float);
  const double total = packed + double(voxels) * double(sizeof(float) + other_bytes_per_voxel);
  const bool fits = packed <= double(device.max_alloc) && total <= 0.5 * double(device.global_mem);
  return fits ? GradientStorage::stored : GradientStorage::on_the_fly;
}

DensityFetch resolve_density_fetch(DensityFetch requested, const cl::DeviceInfo& device, glm::ivec3 dims) {
  if (requested != DensityFetch::automatic) return requested;
  const bool fits = device.image_support && size_t(dims.x) <= device.image3d_max[0] &&
                    size_t(dims.y) <= device.image3d_max[1] && size_t(dims.z) <= device.image3d_max[2];
  // A device that also calls itself a CPU (Oclgrind says GPU|CPU|ACCELERATOR) counts as a CPU.
  const bool gpu = (device.type & CL_DEVICE_TYPE_GPU) && !(device.type & CL_DEVICE_TYPE_CPU);
  return gpu && fits ? DensityFetch::image : DensityFetch::buffer;
}

DeviceVolume::DeviceVolume(const cl::Context& ctx, const Volume& volume, GradientStorage gradients, DensityFetch fetch,
                           size_t norm_local_size, Storage storage, size_t max_buffer_bytes)
    : ctx_(ctx),
      serial_(++volume_serials),
      desc_(make_volume_desc(volume)),
      // Bricks asked for read the buffer unless an image is asked for too (refused below).
      fetch_(storage == Storage::bricks && fetch == DensityFetch::automatic
                 ? DensityFetch::buffer
                 : resolve_density_fetch(fetch, ctx.device(), volume.dims)),
      gradients_(resolve_gradient_storage(gradients, ctx.device(), volume.voxel_count(),
                                          fetch_ == DensityFetch::image ? sizeof(float) : 0)) {
  // The kernels index voxels with 32-bit integers in places (reductions, the macrocell walk).
  if (volume.voxel_count() > size_t(0x7fffffff))
    throw cl::DeviceLimitError("volume of " + std::to_string(volume.voxel_count()) +
                               " voxels: the device path takes at most 2^31-1 voxels");
  const size_t count = volume.voxel_count();
  const bool stored = gradients_ == GradientStorage::stored;
  dense_bytes_ = dense_device_bytes(count, gradients_, fetch_);
  if (storage == Storage::bricks && fetch_ == DensityFetch::image)
    throw InputError("--storage bricks and --density-fetch image exclude each other (bricks read densities from "
                     "their atlas buffer, not from a 3-D image)");
  // Bricks are weighed unless an image is asked for; chosen under an automatic fetch that gave
  // the dense layout an image (a GPU), they read the buffer instead.
  if (storage != Storage::dense && fetch != DensityFetch::image) {
    const cl::DeviceInfo& device = ctx.device();
    const size_t max_buffer = max_buffer_bytes > 0 ? std::min(max_buffer_bytes, device.max_alloc) : device.max_alloc;
    const BrickPlan plan = plan_bricks(volume);
    // Automatic gradients with bricks: stored when the layout that would be used with them fits
    // (bricks page, so only the total counts: half the global memory, as for dense).
    if (gradients == GradientStorage::automatic) {
      const BrickLayout l = vr::brick_layout(plan, GradientStorage::stored, max_buffer);
      const size_t dense_stored = dense_device_bytes(count, GradientStorage::stored, fetch_);
      const bool bricks_chosen = resolve_storage(storage, dense_stored, l.bytes(), fetch) == Storage::bricks;
      if (bricks_chosen && l.pages <= VR_BRICK_MAX_PAGES && double(l.bytes()) <= 0.5 * double(device.global_mem)) {
        gradients_ = GradientStorage::stored;
        dense_bytes_ = dense_stored;
      }
    }
    brick_layout_ = vr::brick_layout(plan, gradients_, max_buffer);
    planned_brick_bytes_ = brick_layout_.bytes();
    if (resolve_storage(storage, dense_bytes_, planned_brick_bytes_, fetch) == Storage::bricks) {
      fetch_ = DensityFetch::buffer;
      build_bricks(volume, plan);
      return;
    }
  }
  density_ = cl::Buffer(ctx, count * sizeof(float), CL_MEM_READ_ONLY, "density volume");
  if (stored) gradient_density_ = cl::Buffer(ctx, count * 4 * sizeof(float), CL_MEM_READ_WRITE, "gradient+density volume");
  desc_buffer_ = cl::Buffer(ctx, sizeof(gpu::VolumeDesc), CL_MEM_READ_ONLY, "volume descriptor");
  cl::Buffer partial(ctx, kNormGroups * sizeof(float), CL_MEM_WRITE_ONLY, "norm partials");

  cl_event ev = nullptr;
  density_.write(ctx, volume.density.data(), count * sizeof(float), &ev);
  times_.upload_ms = cl::event_milliseconds(ev);
  if (fetch_ == DensityFetch::image) {
    try {
      density_image_ = cl::Image3D(ctx, size_t(volume.dims.x), size_t(volume.dims.y), size_t(volume.dims.z),
                                   volume.density.data(), "density image", &ev);
      times_.upload_ms += cl::event_milliseconds(ev);
    } catch (const vr::Error&) {
      // An image asked for is an error; under `automatic` (no CL_R/CL_FLOAT 3-D images, no room,
      // a driver refusing the size) the buffer serves.
      if (fetch != DensityFetch::automatic) throw;
      fetch_ = DensityFetch::buffer;
    }
  }
  desc_buffer_.write(ctx, &desc_, sizeof(desc_));

  static const std::vector<std::string> files = {"shared_types.h", "common.cl", "gradient.cl"};
  const cl::Program program(ctx, files);

  if (stored) {
    cl::Kernel grad(program, "compute_gradients");
    grad.set_arg(0, density_);
    grad.set_arg(1, desc_buffer_);
    grad.set_arg(2, gradient_density_);
    const size_t global[3] = {size_t(volume.dims.x), size_t(volume.dims.y), size_t(volume.dims.z)};
    cl::launch_default(ctx, grad, 3, global, &ev);
    times_.gradient_ms = cl::event_milliseconds(ev);
  }

  // The max norm from the stored gradients, or from the density with the same stencil, in
  // kNormGroups groups of a size the device allows (or the one asked for, cut to what it allows),
  // with one float of local scratch per work-item.
  cl::Kernel norm(program, stored ? "gradient_norm_max" : "gradient_norm_max_density");
  const cl::LaunchLimits limits = cl::query_launch_limits(ctx, norm);
  const size_t group = norm_local_size > 0
                           ? cl::choose_local_size(limits, {norm_local_size, 1, 1}, sizeof(cl_float))[0]
                           : cl::choose_local_size(limits, cl::default_local_size(limits, 1), sizeof(cl_float))[0];
  norm_local_size_ = group;
  const cl_uint n = cl_uint(count);
  const cl_uint chunk = cl_uint((count + group * kNormGroups - 1) / (group * kNormGroups));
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
  norm.launch(ctx, 1, &nglobal, &nlocal, &ev);
  times_.norm_ms = cl::event_milliseconds(ev);
  std::vector<float> parts(kNormGroups);
  partial.read(ctx, parts.data(), parts.size() * sizeof(float));
  desc_.max_gradient_norm = *std::max_element(parts.begin(), parts.end());
  desc_buffer_.write(ctx, &desc_, sizeof(desc_));

  // Macrocell min/max for empty-space skipping; small, so it is read back and classified on the
  // host per render (the rule depends on the classifier).
  macro_dims_ = macrocell_dims(volume.dims);
  const size_t cells = size_t(macro_dims_.x) * size_t(macro_dims_.y) * size_t(macro_dims_.z);
  cl::Buffer min_max(ctx, cells * sizeof(cl_float2), CL_MEM_WRITE_ONLY, "macrocells");
  const cl::Program macro_program(ctx, {"shared_types.h", "common.cl", "macrocell.cl"});
  cl::Kernel build(macro_program, "build_macrocells");
  build.set_arg(0, density_);
  build.set_arg(1, desc_buffer_);
  const cl_int4 grid = {{macro_dims_.x, macro_dims_.y, macro_dims_.z, kMacrocellSize}};
  build.set_arg(2, grid);
  build.set_arg(3, min_max);
  const size_t cglobal[3] = {size_t(macro_dims_.x), size_t(macro_dims_.y), size_t(macro_dims_.z)};
  cl::launch_default(ctx, build, 3, cglobal, &ev);
  times_.macrocell_ms = cl::event_milliseconds(ev);
  macro_min_max_.resize(cells);
  min_max.read(ctx, macro_min_max_.data(), cells * sizeof(cl_float2));
}

void DeviceVolume::build_bricks(const Volume& volume, const BrickPlan& plan) {
  storage_ = Storage::bricks;
  brick_grid_ = plan.grid;
  occupied_bricks_ = plan.occupied;
  const BrickLayout& l = brick_layout_;
  const cl::DeviceInfo& device = ctx_.device();
  if (l.pages > VR_BRICK_MAX_PAGES)
    throw cl::DeviceLimitError("brick storage of " + cl::format_mib(l.bytes()) + " needs " + std::to_string(l.pages) +
                               " atlas buffers of at most " +
                               cl::format_mib((l.slot_floats() * sizeof(float)) << l.page_shift) +
                               " (the largest allocation); the kernels take at most " +
                               std::to_string(VR_BRICK_MAX_PAGES) + " (" + device.name + ")");
  if (l.bytes() > device.global_mem)
    throw cl::DeviceLimitError("brick storage needs " + cl::format_mib(l.bytes()) + " but the device has " +
                               cl::format_mib(device.global_mem) + " of global memory (" + device.name + ")");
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

  // Brick layer bz needs z-planes bz*8-1 .. bz*8+9 (render/bricks.h): at most 11 of them on the
  // device at a time.
  const glm::ivec3 n = volume.dims, g = plan.grid;
  const size_t plane = size_t(n.x) * size_t(n.y), layer = size_t(g.x) * size_t(g.y);
  const int max_planes = std::min(n.z, kBrickSize + 3);
  cl::Buffer planes(ctx_, plane * size_t(max_planes) * sizeof(float), CL_MEM_READ_ONLY, "brick build planes");
  cl::Buffer slots(ctx_, layer * sizeof(cl_int), CL_MEM_READ_ONLY, "brick build slots");
  cl::Buffer norms(ctx_, layer * sizeof(cl_float), CL_MEM_WRITE_ONLY, "brick build norms");
  const cl::Program program(ctx_, {"shared_types.h", "common.cl", "bricks.cl"},
                            {{"VR_MODE_STORAGE", std::to_string(VR_STORAGE_BRICKS)},
                             {"VR_MODE_GRADIENTS", std::to_string(mode_define(gradients_))}});
  cl::Kernel fill(program, "fill_brick_slab"), norm(program, "brick_slab_norms");
  const cl_int4 grid = {{g.x, g.y, g.z, 0}};
  std::vector<cl_int> layer_slots(layer);
  std::vector<float> layer_norms(layer);
  float max_norm = 0.0f;
  for (int bz = 0; bz < g.z; ++bz) {
    const int z_first = std::max(bz * kBrickSize - 1, 0), z_last = std::min(bz * kBrickSize + kBrickSize + 1, n.z - 1);
    // The layer's slots, and the pages they lie in (one buffer: "page" 0 is the brick buffer).
    std::uint32_t first_slot = kBrickConstant, last_slot = 0;
    for (size_t b = 0; b < layer; ++b) {
      const std::uint32_t e = plan.index[size_t(bz) * layer + b];
      if (e & kBrickConstant) continue;
      first_slot = std::min(first_slot, e);
      last_slot = std::max(last_slot, e);
    }
    if (first_slot == kBrickConstant) continue;  // a layer of constants: nothing to store, every gradient 0
    planes.write(ctx_, volume.density.data() + plane * size_t(z_first), plane * size_t(z_last - z_first + 1) * sizeof(float),
                 &ev);
    times_.upload_ms += cl::event_milliseconds(ev);
    for (cl::Kernel* k : {&fill, &norm}) {
      k->set_arg(0, planes);
      k->set_arg(1, desc_buffer_);
      k->set_arg(2, cl_int(z_first));
      k->set_arg(3, cl_int(bz));
      k->set_arg(4, slots);
      k->set_arg(5, grid);
    }
    const size_t page_first = l.pages > 0 ? first_slot >> l.page_shift : 0;
    const size_t page_last = l.pages > 0 ? last_slot >> l.page_shift : 0;
    for (size_t page = page_first; page <= page_last; ++page) {
      // Slots within this page (-1: constant, or in another page).
      for (size_t b = 0; b < layer; ++b) {
        const std::uint32_t e = plan.index[size_t(bz) * layer + b];
        const bool here = !(e & kBrickConstant) && (l.pages == 0 || (e >> l.page_shift) == page);
        layer_slots[b] = !here ? -1 : l.pages == 0 ? cl_int(e) : cl_int(e & ((1u << l.page_shift) - 1u));
      }
      slots.write(ctx_, layer_slots.data(), layer * sizeof(cl_int));
      fill.set_arg(6, cl_int(l.pages > 0 ? 0 : l.atlas_offset));
      fill.set_arg(7, l.pages > 0 ? brick_pages_[page] : bricks_);
      const size_t fill_global[3] = {size_t(g.x) * size_t(l.slot_edge), size_t(g.y) * size_t(l.slot_edge),
                                     size_t(l.slot_edge)};
      cl::launch_default(ctx_, fill, 3, fill_global, &ev);
      times_.gradient_ms += cl::event_milliseconds(ev);
    }
    // The norms of every non-constant brick of the layer.
    for (size_t b = 0; b < layer; ++b) layer_slots[b] = plan.index[size_t(bz) * layer + b] & kBrickConstant ? -1 : 0;
    slots.write(ctx_, layer_slots.data(), layer * sizeof(cl_int));
    norm.set_arg(6, norms);
    const size_t norm_global[2] = {size_t(g.x), size_t(g.y)};
    cl::launch_default(ctx_, norm, 2, norm_global, &ev);
    times_.norm_ms += cl::event_milliseconds(ev);
    norms.read(ctx_, layer_norms.data(), layer * sizeof(float));
    for (float m : layer_norms) max_norm = std::max(max_norm, m);
  }
  desc_.max_gradient_norm = max_norm;
  desc_buffer_.write(ctx_, &desc_, sizeof(desc_));
  // The macrocells are the bricks: their min/max comes with the plan.
  macro_dims_ = g;
  macro_min_max_ = plan.min_max;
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
  return density_.bytes() * (fetch_ == DensityFetch::image ? 2 : 1) +
         (gradients_ == GradientStorage::stored ? gradient_density_.bytes() : 0);
}

std::vector<float> DeviceVolume::download_gradient_density() const {
  const cl::Buffer& packed = gradient_density();
  std::vector<float> out(packed.bytes() / sizeof(float));
  packed.read(ctx_, out.data(), packed.bytes());
  return out;
}

}  // namespace vr
