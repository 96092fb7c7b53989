#include "util/path.h"

#include <cctype>
#include <cstdio>

namespace vr {
namespace {

// Index of the extension's dot, or npos when the last path component has none.
std::string::size_type extension_dot(const std::string& path) {
  const auto dot = path.find_last_of('.');
  const auto slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return std::string::npos;
  return dot;
}

}  // namespace

std::string lower_extension(const std::string& path) {
  const auto dot = extension_dot(path);
  if (dot == std::string::npos) return "";
  std::string e = path.substr(dot + 1);
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string without_extension(const std::string& path) {
  const auto dot = extension_dot(path);
  return dot == std::string::npos ? path : path.substr(0, dot);
}

std::string frame_path(const std::string& path, int frame) {
  char number[16];
  std::snprintf(number, sizeof(number), "_%04d", frame);
  const auto dot = extension_dot(path);
  return dot == std::string::npos ? path + number : path.substr(0, dot) + number + path.substr(dot);
}

}  // namespace vr
