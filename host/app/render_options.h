// Command-line options of `render`, `compare` (and later `bench`): scene, camera, output.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/options.h"
#include "image/compare.h"
#include "image/image.h"
#include "scene/settings.h"

namespace vr::app {

struct RenderOptions {
  RenderSettings settings;
  std::string interp = "trilinear", composite = "forward", shadows = "none", gradients = "auto", density_fetch = "auto",
              storage = "auto";
  std::string classifier = "report", blend = "composite", projection = "perspective";
  std::string tf_file, colormap, opacity_points;
  std::vector<std::string> clips;
  std::vector<float> light, light_offset, light_color, background, camera_pos, look_at, up;
  std::vector<float> light_dir, absorb, scatter, emission_range, blackbody_kelvin;
  std::optional<float> azimuth, elevation, distance, ortho_height;
  bool one_sided = false, no_shading = false, no_skipping = false;
  float gamma = 2.2f;
  bool alpha = false;
  int bit_depth = 8;
  std::string exr_type = "half";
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

// The settings resolved for a volume already loaded (the Python module's) and the camera placed,
// validated: load_scene() without the loading.
struct ResolvedRender {
  RenderSettings settings;
  Camera camera;
};
ResolvedRender resolve_for(const Volume& volume, const RenderOptions& render);

// What `render` writes, not what it draws: --out, --depth, the video flags, the progress line,
// --frames, --orbit, --sequence (after the volume options, which --sequence excludes).
struct RenderRunOptions {
  std::string out;
  std::string depth;                  // one-channel PFM of the depth
  std::optional<int> fps, crf;        // video
  bool keep_frames = false;           // video: the PNGs too
  bool progress = false, quiet = false;
  int frames = 0;
  float orbit = 360.0f;
  std::vector<std::string> sequence;  // a time series, one frame per file
};
void add_render_run_options(CLI::App& cmd, RenderRunOptions& opt);
// The default device-vs-reference tolerance for a scene's modes (docs/accuracy.md), shared by
// `compare` and `check`. `gpu_sampler`: trilinear densities came from a GPU's texture filter,
// which may quantise weights to 8 bits: 4/255, the bound the test suite holds GPUs to (`check`).
Tolerance compare_tolerance(const RenderSettings& settings, bool gpu_sampler = false);

}  // namespace vr::app
