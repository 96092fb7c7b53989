// The work-group shape rule (host/cl/launch_shape.h) on the limits real drivers report, and the
// max-norm reduction on every work-group size a device allows, powers of two or not, 1 included.
#include <algorithm>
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
  // rusticl on llvmpipe: 1024 per group, but 32 for the max-norm kernels; multiple 32.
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

TEST_CASE("every work-group's partial maximum is its chunk's maximum, for group sizes 1 to the widest",
          "[device][gradient][launch]") {
  // The reduction kernel itself on |g| values known on the host (g = (v, 0, 0), v > 0 random), so a
  // work-item whose value a group size drops shows in that group's partial.
  const auto& ctx = test::device_context();
  const cl::Program program(ctx, {"shared_types.h", "common.cl", "gradient.cl"});
  cl::Kernel norm(program, "gradient_norm_max");
  const cl::LaunchLimits lim = cl::query_launch_limits(ctx, norm);
  const size_t widest = cl::choose_local_size(lim, {1u << 20, 1, 1}, sizeof(cl_float))[0];
  const cl_uint count = 5000, groups = 16;
  std::vector<cl_float4> values(count);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.5f, 2.0f);
  for (auto& v : values) v = {{u(rng), 0.0f, 0.0f, 0.0f}};
  cl::Buffer input(ctx, count * sizeof(cl_float4), CL_MEM_READ_ONLY);
  input.write(ctx, values.data(), count * sizeof(cl_float4));
  cl::Buffer partial(ctx, groups * sizeof(cl_float), CL_MEM_WRITE_ONLY);
  std::vector<size_t> sizes = {1, 2, 3, 5, 6, 7, 12, 13, 31, 33, 64, 100, widest};
  for (size_t group : sizes) {
    if (group > widest) continue;
    const cl_uint chunk = cl_uint((count + group * groups - 1) / (group * groups));
    norm.set_arg(0, input);
    norm.set_arg(1, count);
    norm.set_arg(2, chunk);
    norm.set_arg(3, partial);
    norm.set_local_arg(4, group * sizeof(cl_float));
    const size_t global = group * groups;
    norm.launch(ctx, 1, &global, &group);
    std::vector<float> got(groups);
    partial.read(ctx, got.data(), groups * sizeof(float));
    for (cl_uint g = 0; g < groups; ++g) {
      float want = 0.0f;
      for (size_t i = g * group * chunk; i < std::min<size_t>((g + 1) * group * chunk, count); ++i)
        want = std::max(want, values[i].s[0]);
      INFO("group size " << group << ", group " << g);
      // length() of (v, 0, 0) is v up to the device's sqrt rounding; a dropped work-item would
      // give another value of the chunk, far more than 1e-6 away.
      CHECK(got[g] == Approx(want).epsilon(1e-6));
    }
  }
}
