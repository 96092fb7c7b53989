// Error types that carry an exit code, so main() can map every failure to one documented
// status and one line on stderr. See docs/usage.md "Exit codes".
#pragma once
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace vr {

enum ExitCode : int {
  kExitOk = 0,
  kExitOutOfTolerance = 1,  // `compare`, `check`: renderers differ beyond the tolerance (only these)
  kExitBadInput = 2,     // bad command line, malformed input file, unwritable output
  kExitNoDevice = 3,     // no OpenCL platform/device, or the requested one does not exist
  kExitKernelBuild = 4,  // an OpenCL program failed to build (the log is printed)
  kExitDeviceLimit = 5,  // the device cannot hold the volume/image, or ran out of resources
  kExitInternal = 70,    // an unexpected (internal) error: a bug or a failing driver (BSD EX_SOFTWARE)
  kExitInterrupted = 130,
};

// Base class: a message meant for the user, and the exit code that goes with it.
class Error : public std::runtime_error {
 public:
  Error(int exit_code, const std::string& message) : std::runtime_error(message), exit_code_(exit_code) {}
  int exit_code() const noexcept { return exit_code_; }

 private:
  int exit_code_;
};

// Malformed file, impossible size, bad option value: the user's input is at fault.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(kExitBadInput, message) {}
};

// User text inside a message: quoted, shortened to 60 characters, control characters replaced, so
// the message stays one line whatever the input holds.
inline std::string shown(std::string_view text) {
  constexpr std::size_t kMaxShown = 60;
  std::string out = "'";
  for (std::size_t i = 0; i < text.size() && i < kMaxShown; ++i)
    out += static_cast<unsigned char>(text[i]) < 0x20 ? '?' : text[i];
  if (text.size() > kMaxShown) out += "...";
  return out + "'";
}

}  // namespace vr
