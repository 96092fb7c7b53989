// Looks up embedded kernel files, or loads them from VOLRENDER_KERNEL_DIR during development.
#include "cl/kernel_source.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "util/error.h"

namespace vr::cl {

std::string kernel_source(const std::string& name) {
  if (const char* dir = std::getenv("VOLRENDER_KERNEL_DIR"); dir && *dir) {
    const std::string path = std::string(dir) + "/" + name;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw vr::Error(kExitBadInput, "cannot read kernel file " + path + " (from VOLRENDER_KERNEL_DIR)");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  for (const auto& k : embedded_kernels())
    if (k.name == name) return std::string(k.text);
  throw vr::Error(kExitInternal, "kernel file " + name + " is not embedded in this binary");
}

}  // namespace vr::cl
