// Upload, gradient kernel and max-norm reduction for DeviceVolume.
#include "render/device_volume.h"

#include <algorithm>
#include <atomic>
#include <stdexcept>

#include "render/params.h"
#include "scene/settings.h"

namespace vr {
namespace {
constexpr size_t kNormGroup = 64;   // must match NORM_GROUP_SIZE passed to gradient.cl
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

DeviceVolume::DeviceVolume(const cl::Context& ctx, const Volume& volume, GradientStorage gradients, DensityFetch fetch)
    : ctx_(ctx),
      serial_(++volume_serials),
      desc_(make_volume_desc(volume)),
      fetch_(resolve_density_fetch(fetch, ctx.device(), volume.dims)),
      gradients_(resolve_gradient_storage(gradients, ctx.device(), volume.voxel_count(),
                                          fetch_ == DensityFetch::image ? sizeof(float) : 0)) {
  // The kernels index voxels with 32-bit integers in places (reductions, the macrocell walk).
  if (volume.voxel_count() > size_t(0x7fffffff))
    throw cl::DeviceLimitError("volume of " + std::to_string(volume.voxel_count()) +
                               " voxels: the device path takes at most 2^31-1 voxels");
  const size_t count = volume.voxel_count();
  const bool stored = gradients_ == GradientStorage::stored;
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
  const cl::Program program(ctx, files, {{"NORM_GROUP_SIZE", std::to_string(kNormGroup)}});

  if (stored) {
    cl::Kernel grad(program, "compute_gradients");
    grad.set_arg(0, density_);
    grad.set_arg(1, desc_buffer_);
    grad.set_arg(2, gradient_density_);
    const size_t global[3] = {size_t(volume.dims.x), size_t(volume.dims.y), size_t(volume.dims.z)};
    grad.launch(ctx, 3, global, nullptr, &ev);
    times_.gradient_ms = cl::event_milliseconds(ev);
  }

  // The max norm from the stored gradients, or from the density with the same stencil.
  cl::Kernel norm(program, stored ? "gradient_norm_max" : "gradient_norm_max_density");
  const cl_uint n = cl_uint(count);
  const cl_uint chunk = cl_uint((count + kNormGroup * kNormGroups - 1) / (kNormGroup * kNormGroups));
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
  const size_t nglobal = kNormGroup * kNormGroups, nlocal = kNormGroup;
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
  build.launch(ctx, 3, cglobal, nullptr, &ev);
  times_.macrocell_ms = cl::event_milliseconds(ev);
  macro_min_max_.resize(cells);
  min_max.read(ctx, macro_min_max_.data(), cells * sizeof(cl_float2));
}

const cl::Buffer& DeviceVolume::gradient_density() const {
  if (gradients_ != GradientStorage::stored)
    throw std::logic_error("DeviceVolume: gradients are computed on the fly, none are stored");
  return gradient_density_;
}

size_t DeviceVolume::device_bytes() const {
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
