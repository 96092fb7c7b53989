// What the device path derives from a scene: the camera basis and descriptor, the light
// position, the clipped box, macrocell and light-grid dims, the VR_MODE_* program defines and the
// kernel's parameter block. This module is the only writer of gpu::RenderParams and of the
// VR_MODE_* defines. The reference derives the same quantities itself, from the scene and the
// written conventions (README), so a bug here shows up as a device-vs-reference difference.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "kernels/shared_types.h"
#include "scene/camera.h"
#include "scene/settings.h"

namespace vr {

struct BrickLayout;  // render/bricks.h

// Orthonormal basis (forward, right, up) of the camera convention (scene/camera.h, docs/conventions.md "Camera").
struct CameraBasis {
  glm::vec3 forward, right, up;
};
CameraBasis camera_basis(const Camera& camera);

gpu::CameraDesc make_camera_desc(const Camera& camera);

// World position of the light for a camera.
glm::vec3 light_position(const RenderSettings& settings, const Camera& camera);

// Cuts a box by the clipping planes. The result may be empty (min > max on some axis: disjoint
// intervals, or an interval outside the box); the kernels' slab test treats such a box as missed,
// so the image is the background, never the interval swapped.
void clip_box(const std::vector<ClipRange>& clips, glm::vec3& box_min, glm::vec3& box_max);

// Macrocell edge in voxel steps for empty-space skipping. With distance leaps (raymarch.cl)
// 8 measured best: kernel instructions at 256x256 (scripts/kernel_instructions.sh) on the VTK
// peer scene 170/168/188 M for 4/8/16, default plume 110/117/136 M; 4 makes the host's
// distance transform 8x larger for no gain.
constexpr int kMacrocellSize = VR_MACROCELL_SIZE;

// Macrocell grid dims for a volume (at least 1 per axis).
glm::ivec3 macrocell_dims(glm::ivec3 volume_dims);

// Dims of the light transmittance grid for a volume.
glm::ivec3 light_grid_dims(const RenderSettings& settings, glm::ivec3 volume_dims);

// The program defines of a scene: the VR_MODE_* switches of raymarch.cl and the integer Phong
// exponents (compiled in so the power unrolls).
// `gradients` and `fetch` are the volume's resolved layout (never automatic).
// `storage` likewise (dense or bricks).
std::vector<std::pair<std::string, std::string>> mode_defines(const RenderSettings& settings, const Camera& camera,
                                                              GradientStorage gradients, DensityFetch fetch,
                                                              Storage storage = Storage::dense);

// The kernel parameter block for a scene.
gpu::RenderParams make_render_params(const RenderSettings& settings, const Camera& camera, const gpu::VolumeDesc& volume);

// The brick fields of a parameter block (VR_STORAGE_BRICKS): bricks per axis, where the constant
// table and the atlas start in the brick buffer, in floats, and the slots of a page.
void set_brick_params(gpu::RenderParams& params, glm::ivec3 brick_grid, const BrickLayout& layout);

}  // namespace vr
