// Host and device agree on the shared struct layouts (kernels/shared_types.h).
#include <cstddef>

#include <catch2/catch.hpp>

#include "device_fixture.h"
#include "kernels/shared_types.h"

using vr::gpu::CameraDesc;
using vr::gpu::RenderParams;
using vr::gpu::VolumeDesc;

TEST_CASE("shared struct layout matches on host and device", "[device][layout]") {
  const auto& ctx = vr::test::device_context();
  const vr::cl::Program program(ctx, vr::test::test_entry_files());
  vr::cl::Kernel probe(program, "layout_probe");
  vr::cl::Buffer out(ctx, 32 * sizeof(cl_int));
  probe.set_arg(0, out);
  const size_t global = 1;
  probe.launch(ctx, 1, &global, nullptr);
  cl_int got[32] = {};
  out.read(ctx, got, sizeof(got));
  const int want[21] = {
      int(sizeof(VolumeDesc)),          int(offsetof(VolumeDesc, origin)),
      int(offsetof(VolumeDesc, box_max)), int(offsetof(VolumeDesc, max_gradient_norm)),
      int(sizeof(CameraDesc)),          int(offsetof(CameraDesc, tan_half_fov)),
      int(offsetof(CameraDesc, height)), int(sizeof(RenderParams)),
      int(offsetof(RenderParams, camera)), int(offsetof(RenderParams, light_position)),
      int(offsetof(RenderParams, light_color)), int(offsetof(RenderParams, dt)),
      int(offsetof(RenderParams, shading_flags)), int(offsetof(RenderParams, early_termination)),
      int(offsetof(RenderParams, clip_max)), int(offsetof(RenderParams, frame_index)),
      int(offsetof(RenderParams, macro_dims)), int(offsetof(RenderParams, light_grid)),
      int(offsetof(RenderParams, light_direction)), int(offsetof(RenderParams, media_scatter)),
      int(offsetof(RenderParams, emission_inv_width))};
  for (int i = 0; i < 21; ++i) {
    INFO("layout probe entry " << i);
    CHECK(got[i] == want[i]);
  }
}
