// The device-volume plan (render/volume_plan.h) without a device: storage, gradient layout and
// density fetch chosen from a described device, the byte counts, and the refusals, for the
// cases DeviceVolume then carries out.
#include <cmath>
#include <string>

#include <catch2/catch.hpp>

#include "render/volume_plan.h"
#include "util/error.h"

using namespace vr;

namespace {

constexpr cl_ulong kMiB = 1024 * 1024;

cl::DeviceInfo device(cl_device_type type, cl_ulong global_mem, cl_ulong max_alloc, bool images = false) {
  cl::DeviceInfo d;
  d.name = "planned device";
  d.type = type;
  d.global_mem = global_mem;
  d.max_alloc = max_alloc;
  d.image_support = images;
  d.image3d_max[0] = d.image3d_max[1] = d.image3d_max[2] = 2048;
  return d;
}

// n^3 voxels: a small sphere of density in an empty box (most bricks constant), or noise that is
// nowhere constant (every brick stored).
Volume volume(int n, bool sparse) {
  Volume v;
  v.dims = glm::ivec3(n);
  v.spacing = glm::vec3(1.0f / float(n));
  v.density.resize(v.voxel_count());
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const float r2 = float((i - 6) * (i - 6) + (j - 6) * (j - 6) + (k - 6) * (k - 6));
        v.density[v.index(i, j, k)] =
            sparse ? (r2 < 16.0f ? 1.0f - r2 / 16.0f : 0.0f)
                   : 0.5f + 0.4f * std::sin(0.9f * float(i) + 1.7f * float(j) + 2.3f * float(k));
      }
  return v;
}

DeviceVolumeRequest request(Storage storage, GradientStorage gradients = GradientStorage::automatic,
                            DensityFetch fetch = DensityFetch::automatic, size_t max_buffer = 0) {
  return {gradients, fetch, storage, max_buffer};
}

}  // namespace

TEST_CASE("plan: dense on a CPU reads the buffer, stores gradients while they fit, and weighs no bricks", "[plan]") {
  const Volume v = volume(48, true);
  const size_t voxels = v.voxel_count();
  const DeviceVolumePlan p = plan_device_volume(device(CL_DEVICE_TYPE_CPU, 1024 * kMiB, 256 * kMiB, true), v,
                                                request(Storage::dense));
  CHECK(p.storage == Storage::dense);
  CHECK(p.fetch == DensityFetch::buffer);  // a CPU's images are emulated: the buffer is faster
  CHECK(p.gradients == GradientStorage::stored);
  CHECK(p.dense_bytes == voxels * 5 * sizeof(float));  // density + packed (gradient, density)
  CHECK(p.planned_brick_bytes == 0);
  CHECK_FALSE(p.bricks.has_value());
  // Packed gradients larger than the largest allocation: computed on the fly.
  const DeviceVolumePlan small = plan_device_volume(
      device(CL_DEVICE_TYPE_CPU, 1024 * kMiB, voxels * 4 * sizeof(float) - 1), v, request(Storage::dense));
  CHECK(small.gradients == GradientStorage::on_the_fly);
  CHECK(small.dense_bytes == voxels * sizeof(float));
}

TEST_CASE("plan: a GPU with images gets an image under automatic, which may fall back; one asked for may not", "[plan]") {
  const Volume v = volume(24, true);
  const cl::DeviceInfo gpu = device(CL_DEVICE_TYPE_GPU, 1024 * kMiB, 256 * kMiB, true);
  const DeviceVolumePlan a = plan_device_volume(gpu, v, request(Storage::dense));
  CHECK(a.fetch == DensityFetch::image);
  CHECK(a.image_falls_back);
  CHECK(a.dense_bytes == v.voxel_count() * 6 * sizeof(float));  // the image's copy counted
  const DeviceVolumePlan asked =
      plan_device_volume(gpu, v, request(Storage::dense, GradientStorage::stored, DensityFetch::image));
  CHECK(asked.fetch == DensityFetch::image);
  CHECK_FALSE(asked.image_falls_back);
}

TEST_CASE("plan: automatic storage takes bricks for a sparse volume, and they read the buffer even on a GPU", "[plan]") {
  const Volume v = volume(64, true);
  const cl::DeviceInfo gpu = device(CL_DEVICE_TYPE_GPU, 1024 * kMiB, 256 * kMiB, true);
  const DeviceVolumePlan p = plan_device_volume(gpu, v, request(Storage::automatic));
  REQUIRE(p.bricks.has_value());
  CHECK(p.storage == Storage::bricks);
  CHECK(p.fetch == DensityFetch::buffer);
  CHECK_FALSE(p.image_falls_back);
  CHECK(p.gradients == GradientStorage::stored);
  CHECK(p.planned_brick_bytes == p.brick_layout.bytes());
  CHECK(double(p.planned_brick_bytes) <= kBrickAutoMaxFraction * double(p.dense_bytes));
  CHECK(p.brick_layout.pages == 0);
  // Noise everywhere: bricks would cost more than dense, so automatic keeps dense (and says what
  // bricks would have cost).
  const DeviceVolumePlan dense = plan_device_volume(gpu, volume(33, false), request(Storage::automatic));
  CHECK(dense.storage == Storage::dense);
  CHECK(dense.fetch == DensityFetch::image);
  CHECK(dense.planned_brick_bytes > 0);
}

TEST_CASE("plan: automatic gradients with bricks are stored when the paged brick layout fits", "[plan]") {
  // Dense packed gradients do not fit this device's largest allocation, bricks in pages do.
  const Volume v = volume(64, true);
  const size_t voxels = v.voxel_count();
  const cl::DeviceInfo d = device(CL_DEVICE_TYPE_CPU, 1024 * kMiB, voxels * 4 * sizeof(float) / 2);
  const DeviceVolumePlan dense = plan_device_volume(d, v, request(Storage::dense));
  CHECK(dense.gradients == GradientStorage::on_the_fly);
  const DeviceVolumePlan bricks = plan_device_volume(d, v, request(Storage::bricks));
  CHECK(bricks.storage == Storage::bricks);
  CHECK(bricks.gradients == GradientStorage::stored);
  CHECK(bricks.dense_bytes == voxels * 5 * sizeof(float));  // dense counted as it would store them
  // Gradients asked for by name are kept.
  const DeviceVolumePlan otf = plan_device_volume(d, v, request(Storage::bricks, GradientStorage::on_the_fly));
  CHECK(otf.gradients == GradientStorage::on_the_fly);
  CHECK(otf.brick_layout.words == 1);
}

TEST_CASE("plan: refusals name the limit (bricks with an image, too many voxels, pages, memory)", "[plan]") {
  const cl::DeviceInfo cpu = device(CL_DEVICE_TYPE_CPU, 1024 * kMiB, 256 * kMiB, true);
  CHECK_THROWS_AS(plan_device_volume(cpu, volume(16, true),
                                     request(Storage::bricks, GradientStorage::stored, DensityFetch::image)),
                  InputError);
  // An image asked for with automatic storage keeps dense: bricks are not even weighed.
  const DeviceVolumePlan image = plan_device_volume(
      cpu, volume(16, true), request(Storage::automatic, GradientStorage::stored, DensityFetch::image));
  CHECK(image.storage == Storage::dense);
  CHECK_FALSE(image.bricks.has_value());

  Volume huge;  // dims only: the count is refused before any voxel is read
  huge.dims = {2048, 2048, 1024};
  try {
    plan_device_volume(cpu, huge, request(Storage::dense));
    FAIL("no error for 2^32 voxels");
  } catch (const cl::DeviceLimitError& e) {
    CHECK(std::string(e.what()).find("at most 2^31-1 voxels") != std::string::npos);
  }
  // 64 stored bricks in pages of one slot: more than the kernels' VR_BRICK_MAX_PAGES.
  try {
    plan_device_volume(cpu, volume(33, false),
                       request(Storage::bricks, GradientStorage::stored, DensityFetch::automatic,
                               9 * 9 * 9 * 4 * sizeof(float)));
    FAIL("no error for 64 atlas pages");
  } catch (const cl::DeviceLimitError& e) {
    CHECK(std::string(e.what()).find("needs 64 atlas buffers") != std::string::npos);
  }
  // More bricks than the device's global memory.
  try {
    plan_device_volume(device(CL_DEVICE_TYPE_CPU, 64 * 1024, 256 * kMiB), volume(33, false),
                       request(Storage::bricks, GradientStorage::stored));
    FAIL("no error for bricks beyond global memory");
  } catch (const cl::DeviceLimitError& e) {
    CHECK(std::string(e.what()).find("of global memory (planned device)") != std::string::npos);
  }
}
