// Scene files: every option of a subcommand as one JSON object ({"dt": 0.005, "light-offset":
// [5, 0, 0], "shadows": "rays", ...}, keys = long flag names), read with `--scene FILE` (flags on
// the command line override it) and written with `--dump-scene FILE` (the effective values,
// defaults included), so a render can be replayed exactly.
#pragma once
#include <istream>
#include <string>

#include <CLI/CLI.hpp>

namespace vr::app {

struct SceneFileOptions {
  std::string scene_path;  // --scene
  std::string dump_path;   // --dump-scene
};

// Adds --scene and --dump-scene to a subcommand.
void add_scene_file_options(CLI::App& cmd, SceneFileOptions& options);

// Call first in the subcommand's callback: fills every option not given on the command line
// from the scene file (validated like a flag), then writes --dump-scene if asked.
void apply_scene_file(CLI::App& cmd, const SceneFileOptions& options);

// The scene-file step on JSON from any source (the Python module's scene dicts and paths);
// `origin` names it in messages. `volume_given`: a volume comes from elsewhere, so the scene's
// volume and its file options are skipped as when the command line gives one.
void apply_scene_json(CLI::App& cmd, std::istream& json, const std::string& origin, bool volume_given);

}  // namespace vr::app
