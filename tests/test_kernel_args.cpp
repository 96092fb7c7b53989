// render_image's parameter table (render/raymarch_program.h), the host's one copy of the kernel's
// signature, against the compiled kernel's own argument names (clGetKernelArgInfo of a build
// with -cl-kernel-arg-info) in every build whose signature differs; and binding refuses a
// parameter without a value.
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "cl/kernel_source.h"
#include "device_fixture.h"
#include "render/raymarch_program.h"

using namespace vr;

namespace {

// The ray-march program's text for a build, as cl::Program assembles it, compiled with the
// argument info (and no binary cache: a cached binary need not carry it).
cl::Program program_with_arg_info(const RenderImageBuild& b) {
  std::vector<std::pair<std::string, std::string>> defines = {{"VR_MODE_DEPTH", b.depth ? "1" : "0"}};
  if (b.density_image) defines.emplace_back("VR_MODE_DENSITY", std::to_string(VR_DENSITY_IMAGE));
  if (b.brick_pages) {
    defines.emplace_back("VR_MODE_STORAGE", std::to_string(VR_STORAGE_BRICKS));
    defines.emplace_back("VR_BRICK_PAGED", "1");
  }
  if (b.preintegrated) {
    defines.emplace_back("VR_MODE_PREINTEGRATE", "1");
    defines.emplace_back("VR_MODE_CLASSIFIER", std::to_string(VR_CLASSIFIER_TF));
  }
  if (b.emission || b.tint) defines.emplace_back("VR_MODE_CLASSIFIER", std::to_string(VR_CLASSIFIER_MEDIA));
  if (b.emission) defines.emplace_back("VR_MEDIA_EMISSION", "1");
  if (b.tint) defines.emplace_back("VR_MEDIA_TINT", "1");
  std::string source;
  for (const auto& [name, value] : defines) source += "#define " + name + " " + value + "\n";
  for (const std::string& f : raymarch_program_files()) source += "#line 1 \"" + f + "\"\n" + cl::kernel_source(f) + "\n";
  return cl::Program::from_source(test::device_context(), source, "-cl-kernel-arg-info", "", "render_image");
}

std::vector<std::string> kernel_arg_names(const cl::Kernel& k) {
  cl_uint n = 0;
  REQUIRE(clGetKernelInfo(k.get(), CL_KERNEL_NUM_ARGS, sizeof(n), &n, nullptr) == CL_SUCCESS);
  std::vector<std::string> names;
  for (cl_uint i = 0; i < n; ++i) {
    size_t bytes = 0;
    REQUIRE(clGetKernelArgInfo(k.get(), i, CL_KERNEL_ARG_NAME, 0, nullptr, &bytes) == CL_SUCCESS);
    std::string name(bytes, '\0');
    REQUIRE(clGetKernelArgInfo(k.get(), i, CL_KERNEL_ARG_NAME, bytes, name.data(), nullptr) == CL_SUCCESS);
    name.resize(name.find('\0') == std::string::npos ? name.size() : name.find('\0'));
    names.push_back(name);
  }
  return names;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

TEST_CASE("render_image's parameter table names the kernel's arguments in order in every build", "[device][args]") {
  const bool images = test::device_context().device().image_support;
  int builds = 0;
  // Every combination of depth, density image and brick pages; then the optional parameters of
  // pre-integration and media (emission, tint) alone and with the others.
  std::vector<RenderImageBuild> variants;
  for (int mask = 0; mask < 8; ++mask) variants.push_back({(mask & 1) != 0, (mask & 2) != 0, (mask & 4) != 0});
  variants.push_back({true, false, false, true});
  variants.push_back({false, true, false, false, true});
  variants.push_back({false, false, false, false, false, true});
  variants.push_back({true, true, false, false, true, true});
  for (const RenderImageBuild& b : variants) {
    if (b.density_image && b.brick_pages) continue;  // refused by the host and by the kernel (#error)
    if (b.density_image && !images) continue;         // no image3d_t on this device
    INFO("depth " << b.depth << ", density image " << b.density_image << ", brick pages " << b.brick_pages
                  << ", pre-integrated " << b.preintegrated << ", emission " << b.emission << ", tint " << b.tint);
    const cl::Program program = program_with_arg_info(b);
    const cl::Kernel kernel(program, "render_image");
    const std::vector<std::string> want = render_image_param_names(b), got = kernel_arg_names(kernel);
    INFO("table: " << joined(want) << "\nkernel: " << joined(got));
    CHECK(got == want);
    ++builds;
  }
  CHECK(builds >= (images ? 10 : 7));
}

TEST_CASE("binding render_image's arguments refuses a parameter without a value", "[device][args]") {
  const cl::Program program = program_with_arg_info({});
  cl::Kernel kernel(program, "render_image");
  cl::Buffer any(test::device_context(), 64, CL_MEM_READ_WRITE);
  RenderImageArgs a;
  a.volume_buffer = a.gradient_density = a.lut = a.macro_leap_codes = a.light_volume = a.params = a.image =
      a.sample_counts = any.get();
  CHECK_NOTHROW(bind_render_image_args(kernel, {}, a));
  // A depth build needs depth_out; one without it ignores a value given.
  CHECK_THROWS_WITH(bind_render_image_args(kernel, {true, false, false}, a),
                    Catch::Contains("no value for parameter depth_out"));
  a.lut = nullptr;
  CHECK_THROWS_WITH(bind_render_image_args(kernel, {}, a), Catch::Contains("no value for parameter lut"));
}
