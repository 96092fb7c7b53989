// The rendering modes, one table each: the enum value, its name on the command line and in scene
// files, and the kernel's VR_* define it is compiled in as (kernels/shared_types.h). The enums,
// the option checks, the name <-> value conversions and the program defines all come from these
// tables, so a new mode is one line here plus its kernel and reference code.
#pragma once
#include <array>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "kernels/shared_types.h"

namespace vr {

// X(enum value, name, device define); a mode resolved on the host before rendering has -1.
#define VR_INTERP_MODES(X) X(nearest, "nearest", VR_INTERP_NEAREST) X(trilinear, "trilinear", VR_INTERP_TRILINEAR)
#define VR_COMPOSITE_MODES(X) X(forward, "forward", VR_COMPOSITE_FORWARD) X(backward, "backward", VR_COMPOSITE_BACKWARD)
#define VR_SHADOW_MODES(X) \
  X(none, "none", VR_SHADOWS_NONE) X(rays, "rays", VR_SHADOWS_RAYS) X(volume, "volume", VR_SHADOWS_VOLUME)
#define VR_CLASSIFIER_MODES(X) X(report, "report", VR_CLASSIFIER_REPORT) X(tf, "tf", VR_CLASSIFIER_TF) \
  X(media, "media", VR_CLASSIFIER_MEDIA)
#define VR_BLEND_MODES(X)                                                                                  \
  X(composite, "composite", VR_BLEND_COMPOSITE) X(mip, "mip", VR_BLEND_MIP) X(minip, "minip", VR_BLEND_MINIP) \
  X(average, "average", VR_BLEND_AVERAGE) X(isosurface, "isosurface", VR_BLEND_ISOSURFACE)
#define VR_PROJECTION_MODES(X) \
  X(perspective, "perspective", VR_PROJECTION_PERSPECTIVE) X(orthographic, "orthographic", VR_PROJECTION_ORTHOGRAPHIC)
// Where shading gradients come from on the device: stored per voxel (float gradient packed with
// the density, 20 bytes a voxel with the density buffer), or computed from the density at each
// shaded sample (4 bytes a voxel: a 512^3 volume in 512 MiB). `automatic` stores them when that
// fits the device (see resolve_gradient_storage).
#define VR_GRADIENT_MODES(X) \
  X(automatic, "auto", -1) X(stored, "stored", VR_GRADIENTS_STORED) X(on_the_fly, "on-the-fly", VR_GRADIENTS_ON_THE_FLY)
// Where primary-ray densities are read from: the float buffer with trilinear interpolation in
// code, or a 3-D image through the device's sampler (texture filtering on GPUs; 8-bit filter
// weights on many of them). `automatic`: an image on GPUs that support CL_R/CL_FLOAT 3-D images,
// the buffer elsewhere (on PoCL's CPU device images are emulated and slower: `volrender bench
// --density-fetch image` measures it).
#define VR_DENSITY_FETCH_MODES(X) \
  X(automatic, "auto", -1) X(buffer, "buffer", VR_DENSITY_BUFFER) X(image, "image", VR_DENSITY_IMAGE)

// How the volume lives on the device: dense buffers over the whole box, or an index of 8^3
// bricks (constant ones, usually the background, are a table entry) and an atlas of the others
// with the apron their samples need (kernels/common.cl). `automatic`: bricks when they take at
// most 2/3 of the dense bytes (render/bricks.h, resolve_storage).
#define VR_STORAGE_MODES(X) X(automatic, "auto", -1) X(dense, "dense", VR_STORAGE_DENSE) X(bricks, "bricks", VR_STORAGE_BRICKS)

#define VR_MODE_ENUMERATOR(value, name, define) value,
enum class Interp { VR_INTERP_MODES(VR_MODE_ENUMERATOR) };
enum class Composite { VR_COMPOSITE_MODES(VR_MODE_ENUMERATOR) };
enum class Shadows { VR_SHADOW_MODES(VR_MODE_ENUMERATOR) };
enum class Classifier { VR_CLASSIFIER_MODES(VR_MODE_ENUMERATOR) };
enum class Blend { VR_BLEND_MODES(VR_MODE_ENUMERATOR) };
enum class Projection { VR_PROJECTION_MODES(VR_MODE_ENUMERATOR) };
enum class GradientStorage { VR_GRADIENT_MODES(VR_MODE_ENUMERATOR) };
enum class DensityFetch { VR_DENSITY_FETCH_MODES(VR_MODE_ENUMERATOR) };
enum class Storage { VR_STORAGE_MODES(VR_MODE_ENUMERATOR) };
#undef VR_MODE_ENUMERATOR

// One row of a table.
template <typename Mode>
struct ModeInfo {
  Mode value;
  const char* name;
  int define;
};

template <typename Mode>
struct ModeTable;
#define VR_MODE_ROW(value, name, define) {Enum::value, name, define},
#define VR_MODE_TABLE(Type, TABLE)                          \
  template <>                                               \
  struct ModeTable<Type> {                                  \
    using Enum = Type;                                      \
    static constexpr ModeInfo<Type> rows[] = {TABLE(VR_MODE_ROW)}; \
  };
VR_MODE_TABLE(Interp, VR_INTERP_MODES)
VR_MODE_TABLE(Composite, VR_COMPOSITE_MODES)
VR_MODE_TABLE(Shadows, VR_SHADOW_MODES)
VR_MODE_TABLE(Classifier, VR_CLASSIFIER_MODES)
VR_MODE_TABLE(Blend, VR_BLEND_MODES)
VR_MODE_TABLE(Projection, VR_PROJECTION_MODES)
VR_MODE_TABLE(GradientStorage, VR_GRADIENT_MODES)
VR_MODE_TABLE(DensityFetch, VR_DENSITY_FETCH_MODES)
VR_MODE_TABLE(Storage, VR_STORAGE_MODES)
#undef VR_MODE_TABLE
#undef VR_MODE_ROW

// Every name of a mode, in table order (for option checks and help texts).
template <typename Mode>
std::vector<std::string> mode_names() {
  std::vector<std::string> names;
  for (const auto& row : ModeTable<Mode>::rows) names.emplace_back(row.name);
  return names;
}

template <typename Mode>
const char* mode_name(Mode mode) {
  for (const auto& row : ModeTable<Mode>::rows)
    if (row.value == mode) return row.name;
  throw std::logic_error("mode without a table row");
}

// The value of a name; a name outside the table is a logic error (options are checked against
// mode_names() first).
template <typename Mode>
Mode parse_mode(std::string_view name) {
  for (const auto& row : ModeTable<Mode>::rows)
    if (name == row.name) return row.value;
  throw std::logic_error("unknown mode name " + std::string(name));
}

// The kernel define of a mode; resolved-on-the-host modes (automatic) have none.
template <typename Mode>
int mode_define(Mode mode) {
  for (const auto& row : ModeTable<Mode>::rows)
    if (row.value == mode) {
      if (row.define < 0) break;
      return row.define;
    }
  throw std::logic_error(std::string("mode ") + mode_name(mode) + " has no device define (resolve it first)");
}

}  // namespace vr
