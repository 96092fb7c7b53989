// File names: the one home for extensions (formats and outputs are chosen by them) and for the
// numbered names of frame series.
#pragma once
#include <string>

namespace vr {

// The extension of the last path component, lower-case, without the dot: "png" for "a.b/c.PNG",
// "" for "a.b/c" or "c".
std::string lower_extension(const std::string& path);

// The path without that extension (and its dot); unchanged when there is none.
std::string without_extension(const std::string& path);

// NAME.png -> NAME_0007.png, NAME -> NAME_0007: frames of --frames, --sequence and simulate.
std::string frame_path(const std::string& path, int frame);

}  // namespace vr
