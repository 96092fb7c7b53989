#include "device_fixture.h"

#include <cstdio>
#include <memory>

#include <catch2/catch.hpp>

#include "reference/reference_backend.h"
#include "render/device_backend.h"
#include "render/raymarch_program.h"

namespace vr::test {

std::vector<std::string> test_entry_files() {
  std::vector<std::string> files = raymarch_program_files();
  files.push_back("test_entry.cl");
  return files;
}

const cl::Context& device_context() {
  static std::unique_ptr<cl::Context> ctx;
  static std::string failure;
  if (!ctx && failure.empty()) {
    try {
      cl::DeviceSelector sel;
      sel.fill_from_environment();
      ctx = std::make_unique<cl::Context>(cl::select_device(sel));
      std::fprintf(stderr, "device tests run on: %s (%s)\n", ctx->device().name.c_str(),
                   ctx->device().platform_name.c_str());
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }
  if (!ctx)
    FAIL("no OpenCL device for the device tests: " << failure
                                                    << "\nInstall PoCL (scripts/setup.sh) or opt out explicitly "
                                                       "with `ctest -LE device`.");
  return *ctx;
}

Image render_device(const cl::Context& ctx, const Volume& volume, const RenderSettings& settings, const Camera& camera) {
  DeviceBackend backend(ctx);
  backend.prepare(volume, settings);
  return backend.render(settings, camera).rgba;
}

Image render_reference(const Volume& volume, const RenderSettings& settings, const Camera& camera) {
  reference::ReferenceBackend backend;
  backend.prepare(volume, settings);
  return backend.render(settings, camera).rgba;
}

}  // namespace vr::test
