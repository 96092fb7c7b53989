// JSON scene files as a CLI11 config format. CLI11 2.1 reads config files only for the top-level
// app, so the subcommand applies the items itself: each one feeds the option it names exactly as
// a flag would (same validators), unless the command line already gave that option.
#include "app/scene_file.h"

#include <cstdlib>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "image/image.h"
#include "util/error.h"
#include "util/file.h"

namespace vr::app {
namespace {

// Options that describe the run rather than the scene, never written to a scene file.
bool is_run_option(const std::string& name) {
  return name == "help" || name == "scene" || name == "dump-scene" || name == "version" || name == "progress" ||
         name == "quiet";
}

// A string that is entirely a number becomes a JSON number, so files read naturally.
nlohmann::json to_json_value(const std::string& s) {
  if (s == "true" || s == "false") return nlohmann::json(s == "true");
  if (!s.empty()) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end && *end == '\0' && s.find_first_not_of("0123456789+-.eE") == std::string::npos) {
      // Keep integers integral so they read back into int options.
      if (s.find_first_of(".eE") == std::string::npos) return nlohmann::json(std::strtoll(s.c_str(), nullptr, 10));
      return nlohmann::json(v);
    }
  }
  return nlohmann::json(s);
}

std::string from_json_value(const nlohmann::json& j, const std::string& key) {
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (j.is_number()) return j.dump();  // shortest round-trip text: the float reads back exactly
  if (j.is_string()) return j.get<std::string>();
  throw CLI::ConversionError("scene file: value of '" + key + "' must be a number, string, boolean or array of them");
}

// Whether an option that excludes this one was given (on the command line or by the scene).
bool excluded_by_given(const CLI::Option& opt) {
  for (const CLI::Option* other : opt.get_excludes())
    if (other->count() > 0) return true;
  return false;
}

class JsonSceneConfig final : public CLI::Config {
 public:
  std::string to_config(const CLI::App* app, bool default_also, bool, std::string) const override {
    nlohmann::json j = nlohmann::json::object();
    for (const CLI::Option* opt : app->get_options({})) {
      if (opt->get_lnames().empty()) continue;
      const std::string name = opt->get_lnames()[0];
      if (is_run_option(name)) continue;
      if (excluded_by_given(*opt)) continue;  // e.g. --endian's default beside --procedural
      if (opt->get_type_size() == 0) {  // flag
        if (opt->count() > 0 || default_also) j[name] = opt->count() > 0;
        continue;
      }
      std::vector<std::string> values = opt->results();
      if (values.empty() && default_also && !opt->get_default_str().empty()) values = {opt->get_default_str()};
      if (values.empty()) continue;
      const bool is_list = opt->get_items_expected_max() > 1 || opt->get_expected_max() > 1;
      if (values.size() == 1 && !is_list) {
        j[name] = to_json_value(values[0]);
      } else {
        nlohmann::json a = nlohmann::json::array();
        for (const auto& v : values) a.push_back(to_json_value(v));
        j[name] = a;
      }
    }
    return j.dump(2) + "\n";
  }

  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    nlohmann::json j;
    try {
      input >> j;
    } catch (const nlohmann::json::exception& e) {
      throw CLI::ConversionError(std::string("scene file is not valid JSON: ") + e.what());
    }
    if (!j.is_object()) throw CLI::ConversionError("scene file must hold one JSON object");
    std::vector<CLI::ConfigItem> result;
    for (auto it = j.begin(); it != j.end(); ++it) {
      CLI::ConfigItem item;
      item.name = it.key();
      if (it->is_array()) {
        for (const auto& v : *it) item.inputs.push_back(from_json_value(v, it.key()));
      } else {
        item.inputs.push_back(from_json_value(*it, it.key()));
      }
      result.push_back(std::move(item));
    }
    return result;
  }
};

}  // namespace

void add_scene_file_options(CLI::App& cmd, SceneFileOptions& options) {
  cmd.config_formatter(std::make_shared<JsonSceneConfig>());
  cmd.add_option("--scene", options.scene_path, "scene JSON file (keys = long flag names; command-line flags override it)");
  cmd.add_option("--dump-scene", options.dump_path, "write the effective scene as JSON (replays this render exactly)");
}

void apply_scene_json(CLI::App& cmd, std::istream& in, const std::string& origin, bool volume_given) {
  std::vector<CLI::ConfigItem> items;
  try {
    items = JsonSceneConfig().from_config(in);
  } catch (const CLI::Error& e) {
    throw InputError(origin + ": " + e.what());
  }
  std::set<const CLI::Option*> from_command_line;
  for (const CLI::Option* opt : cmd.get_options({}))
    if (opt->count() > 0) from_command_line.insert(opt);
  // A volume on the command line (--volume, --procedural, --sequence) replaces the scene's
  // together with the options that describe the scene's file (raw layout, --range, --nan-as:
  // those that exclude --procedural).
  CLI::Option* procedural = cmd.get_option_no_throw("--procedural");
  auto is_source = [](const CLI::Option* opt) {
    if (opt->get_lnames().empty()) return false;  // a positional
    const std::string& name = opt->get_lnames()[0];
    return name == "volume" || name == "procedural" || name == "sequence";
  };
  auto is_volume_option = [&](const CLI::Option* opt) {
    return is_source(opt) || (procedural && opt->get_excludes().count(procedural) > 0);
  };
  bool volume_from_command_line = volume_given;
  for (const CLI::Option* opt : from_command_line) volume_from_command_line |= is_source(opt);
  for (const auto& item : items) {
    CLI::Option* opt = cmd.get_option_no_throw("--" + item.name);
    if (!opt || is_run_option(item.name)) throw InputError(origin + ": unknown key '" + item.name + "'");
    if (from_command_line.count(opt)) continue;  // the command line wins
    if (volume_from_command_line && is_volume_option(opt)) continue;
    for (const CLI::Option* other : opt->get_excludes()) {
      if (from_command_line.count(other))
        throw InputError(origin + ": '" + item.name + "' excludes --" + other->get_lnames()[0] +
                         " given on the command line");
      if (other->count() > 0)
        throw InputError(origin + ": '" + item.name + "' and '" + other->get_lnames()[0] +
                         "' exclude each other");
    }
    try {
      opt->add_result(item.inputs);
      opt->run_callback();
    } catch (const CLI::Error& e) {
      throw InputError(origin + ": " + item.name + ": " + e.what());
    }
  }
}

void apply_scene_file(CLI::App& cmd, const SceneFileOptions& options) {
  if (!options.scene_path.empty()) {
    std::ifstream in(options.scene_path);
    if (!in) throw InputError(options.scene_path + ": cannot open scene file");
    apply_scene_json(cmd, in, options.scene_path, false);
  }
  if (!options.dump_path.empty()) write_file_atomically(options.dump_path, cmd.config_to_str(true, false));
}

}  // namespace vr::app
