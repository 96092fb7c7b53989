// File utilities shared by every writer: outputs replace their file atomically, so a failed or
// interrupted write never leaves a half-written file under the final name.
#pragma once
#include <string>

namespace vr {

// Writes `bytes` to `path` atomically (temporary file in the same folder, then rename).
void write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace vr
