#include "device_fixture.h"

#include <cstdio>
#include <memory>

#include <catch2/catch.hpp>

namespace vr::test {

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

}  // namespace vr::test
