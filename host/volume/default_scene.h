// The default scene's volume: one frame of a `volrender simulate` smoke plume, stored in
// data/smoke_plume.nrrd (its command and version: data/README.md) and embedded into the library
// at build time (scripts/embed_data.cmake), so it is found from any working directory and by
// anything that links vr_core.
#pragma once
#include <string_view>

#include "volume/load.h"

namespace vr {

// The embedded file's bytes (generated source).
std::string_view embedded_default_scene();

// The default scene with its densities as stored (0..1; a quantised file's integers divided by
// the type's maximum, not stretched by their min and max), placed by options.world.
Volume load_default_scene(const LoadOptions& options);

// What `info` and messages call it.
inline constexpr const char* kDefaultSceneName = "default scene (data/smoke_plume.nrrd, embedded)";

}  // namespace vr
