// Command-line options of `render`, `compare` (and later `bench`): scene, camera, output.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/options.h"
#include "image/image.h"
#include "scene/settings.h"

namespace vr::app {

struct RenderOptions {
  RenderSettings settings;
  std::string interp = "trilinear", composite = "forward", shadows = "none", gradients = "auto", density_fetch = "auto";
  std::string classifier = "report", blend = "composite", projection = "perspective";
  std::string tf_file, colormap, opacity_points;
  std::vector<std::string> clips;
  std::vector<float> light, light_offset, light_color, background, camera_pos, look_at, up;
  std::optional<float> azimuth, elevation, distance, ortho_height;
  bool one_sided = false, no_shading = false, no_skipping = false;
  float gamma = 2.2f;
  bool alpha = false;
  // Resolves the strings and vectors into `settings` (call after parsing).
  RenderSettings resolve() const;
  EncodeOptions encode_options() const;
};

void add_render_options(CLI::App& cmd, RenderOptions& opt);

// A scene ready to render: the volume loaded, the settings resolved, the camera placed, all
// validated before any rendering work starts.
struct Scene {
  Volume volume;
  RenderSettings settings;
  Camera camera;
};
Scene load_scene(const VolumeOptions& volume, const RenderOptions& render);

}  // namespace vr::app
