// Kernel sources by file name: embedded at build time (scripts/embed_kernels.cmake), or read
// from $VOLRENDER_KERNEL_DIR when that is set, so kernels can be edited without rebuilding.
#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace vr::cl {

struct EmbeddedKernel {
  std::string_view name;
  std::string_view text;
};

const std::vector<EmbeddedKernel>& embedded_kernels();  // generated

// The text of kernels/<name>; throws vr::Error when it does not exist.
std::string kernel_source(const std::string& name);

}  // namespace vr::cl
