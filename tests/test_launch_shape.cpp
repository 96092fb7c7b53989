// The work-group shape rule (host/cl/launch_shape.h) on the limits real drivers report, and the
// max-norm reduction on every work-group size a device allows, powers of two or not, 1 included.
#include <array>
#include <cstring>
#include <random>

#include <catch2/catch.hpp>

#include "cl/launch_shape.h"
#include "device_fixture.h"
#include "reference/gradient.h"
#include "render/device_volume.h"
#include "volume/procedural.h"

using namespace vr;
using Shape = std::array<size_t, 3>;

namespace {

cl::LaunchLimits limits(size_t kernel_wg, size_t multiple, Shape items, size_t local_free) {
  cl::LaunchLimits l;
  l.kernel_work_group = kernel_wg;
  l.preferred_multiple = multiple;
  l.max_item = items;
  l.local_mem_free = local_free;
  return l;
}

size_t product(const Shape& s) { return s[0] * s[1] * s[2]; }

}  // namespace

TEST_CASE("launch shapes: the default on the limits PoCL, rusticl and a GPU report", "[launch]") {
  // PoCL 3.1 CPU: 4096 per group and per axis, multiple 8, 2 MiB local memory.
  const auto pocl = limits(4096, 8, {4096, 4096, 4096}, 2u << 20);
  CHECK(cl::default_local_size(pocl, 1) == Shape{64, 1, 1});
  CHECK(cl::default_local_size(pocl, 2) == Shape{8, 8, 1});
  CHECK(cl::default_local_size(pocl, 3) == Shape{8, 8, 1});
  // rusticl on llvmpipe: 1024 per group, but 32 for a kernel with barriers; multiple 32.
  const auto rusticl_reduce = limits(32, 32, {1024, 1024, 1024}, 32768);
  CHECK(cl::default_local_size(rusticl_reduce, 1) == Shape{32, 1, 1});
  CHECK(cl::default_local_size(rusticl_reduce, 2) == Shape{32, 1, 1});
  const auto rusticl = limits(1024, 32, {1024, 1024, 1024}, 32768);
  CHECK(cl::default_local_size(rusticl, 2) == Shape{32, 2, 1});
  // A GPU with warps of 32 and a kernel limited to 256 by its registers.
  const auto gpu = limits(256, 32, {1024, 1024, 64}, 49152);
  CHECK(cl::default_local_size(gpu, 1) == Shape{64, 1, 1});
  CHECK(cl::default_local_size(gpu, 3) == Shape{32, 2, 1});
  // Multiple 1 (Oclgrind): 8x8.
  CHECK(cl::default_local_size(limits(256, 1, {256, 256, 256}, 1 << 20), 2) == Shape{8, 8, 1});
}

TEST_CASE("launch shapes: any wish is cut to the kernel's, the axes' and local memory's limits", "[launch]") {
  const auto l = limits(48, 16, {64, 5, 1}, 1024);
  // Fits: kept as asked, non-powers of two included.
  CHECK(cl::choose_local_size(l, {3, 5, 1}) == Shape{3, 5, 1});
  CHECK(cl::choose_local_size(l, {1, 1, 1}) == Shape{1, 1, 1});
  CHECK(cl::choose_local_size(l, {0, 0, 0}) == Shape{1, 1, 1});  // at least 1 per axis
  // Per-axis maxima: y <= 5, z <= 1.
  CHECK(cl::choose_local_size(l, {4, 9, 7}) == Shape{4, 5, 1});
  // The work-group limit 48: y is cut first to what x leaves room for (48 / 8 = 6 -> 5 by its
  // axis), then x when y alone cannot make it fit.
  CHECK(cl::choose_local_size(l, {8, 8, 1}) == Shape{8, 5, 1});
  CHECK(cl::choose_local_size(l, {16, 5, 1}) == Shape{16, 3, 1});
  CHECK(cl::choose_local_size(l, {64, 5, 1}) == Shape{48, 1, 1});
  // Local memory: 1024 bytes hold 256 floats, 8 float4 (128 bytes) work-items.
  CHECK(cl::choose_local_size(l, {64, 1, 1}, 4) == Shape{48, 1, 1});
  CHECK(cl::choose_local_size(l, {64, 1, 1}, 128) == Shape{8, 1, 1});
  CHECK_THROWS_AS(cl::choose_local_size(l, {64, 1, 1}, 2048), cl::DeviceLimitError);
  // Every result is within every limit, for many wishes and limits.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    std::uniform_int_distribution<size_t> small(1, 70), big(1, 600);
    const auto r = limits(big(rng), small(rng), {small(rng), small(rng), small(rng)}, big(rng) * 4);
    const Shape wish{small(rng), small(rng), small(rng)};
    const Shape s = cl::choose_local_size(r, wish, 4);
    INFO("trial " << trial);
    CHECK(product(s) <= r.kernel_work_group);
    CHECK(product(s) * 4 <= r.local_mem_free);
    for (size_t a = 0; a < 3; ++a) {
      CHECK(s[a] >= 1);
      CHECK(s[a] <= std::max<size_t>(1, std::min(wish[a], r.max_item[a])));
    }
  }
}

TEST_CASE("the max-norm reduction gives the same bits for every work-group size the device allows",
          "[device][gradient][launch]") {
  const auto& ctx = test::device_context();
  const Volume v = make_procedural("marschner-lobb:21", 1);  // 9261 voxels: ragged chunks
  const float ref_max = reference::max_gradient_norm(reference::central_difference_gradient(v));
  for (GradientStorage storage : {GradientStorage::stored, GradientStorage::on_the_fly}) {
    const DeviceVolume chosen(ctx, v, storage, DensityFetch::buffer);
    INFO("storage " << (storage == GradientStorage::stored ? "stored" : "on the fly") << ", default group "
                    << chosen.norm_local_size());
    CHECK(chosen.norm_local_size() >= 1);
    CHECK(std::fabs(chosen.max_gradient_norm() - ref_max) <= 1e-5 * ref_max);
    // 1, non-powers of two, the default and the largest the kernel takes here.
    std::vector<size_t> sizes = {1, 2, 3, 7, 13, 31, 64, 100};
    {
      const DeviceVolume widest(ctx, v, storage, DensityFetch::buffer, 1u << 20);
      sizes.push_back(widest.norm_local_size());
    }
    for (size_t want : sizes) {
      const DeviceVolume dv(ctx, v, storage, DensityFetch::buffer, want);
      INFO("asked for " << want << ", ran " << dv.norm_local_size());
      CHECK(dv.norm_local_size() <= want);
      if (want <= chosen.norm_local_size()) CHECK(dv.norm_local_size() == want);  // what fits is honoured
      const float a = dv.max_gradient_norm(), b = chosen.max_gradient_norm();
      CHECK(std::memcmp(&a, &b, sizeof(float)) == 0);
    }
  }
}
