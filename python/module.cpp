// volrender._volrender: the pybind11 module behind `import volrender` (python/volrender/ adds the
// pure-Python layer: the Image result type, save(), Renderer.render()). Options go through the
// CLI's own parsers: keyword arguments become the long flags they name (light_offset=(5, 0, 0) ->
// --light-offset=5,0,0) of a CLI11 command built by the same add_*_options() as the executable's
// subcommand, and a scene dict or path goes through the scene-file reader, so names, defaults,
// validation and messages are the CLI's. Rendering itself is in session.cpp.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "app/measure.h"
#include "app/options.h"
#include "app/render_options.h"
#include "app/scene_file.h"
#include "cl/check.h"
#include "session.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "volume/load.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace vr::python {
namespace {

// ---- errors: vr::Error's exit code picks the Python class; the message is the CLI's line.
PyObject* g_error = nullptr;        // volrender.Error (exit 1 and the base of the others)
PyObject* g_input_error = nullptr;  // exit 2, also a ValueError
PyObject* g_no_device = nullptr;    // exit 3
PyObject* g_kernel_build = nullptr; // exit 4
PyObject* g_device_limit = nullptr; // exit 5

void set_error(PyObject* type, const std::string& message, int exit_code, const std::string* log = nullptr) {
  py::object e = py::reinterpret_borrow<py::object>(type)(message);
  e.attr("exit_code") = exit_code;
  if (log) e.attr("log") = *log;
  PyErr_SetObject(type, e.ptr());
}

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const cl::BuildError& e) {
    set_error(g_kernel_build, e.what(), e.exit_code(), &e.log());
  } catch (const vr::Error& e) {
    if (e.exit_code() == kExitInterrupted) {
      // Python's signal check raised KeyboardInterrupt through the poll: keep it.
      if (!PyErr_Occurred()) PyErr_SetNone(PyExc_KeyboardInterrupt);
      return;
    }
    PyObject* type = e.exit_code() == kExitBadInput      ? g_input_error
                     : e.exit_code() == kExitNoDevice    ? g_no_device
                     : e.exit_code() == kExitKernelBuild ? g_kernel_build
                     : e.exit_code() == kExitDeviceLimit ? g_device_limit
                                                         : g_error;
    set_error(type, e.what(), e.exit_code());
  } catch (const CLI::Error& e) {
    set_error(g_input_error, e.what(), kExitBadInput);
  }
}

// throw_if_interrupted() asks Python between tiles (or reference rows) whether Ctrl-C came:
// Python's SIGINT handler only trips a flag that PyErr_CheckSignals() turns into
// KeyboardInterrupt, in the main thread (elsewhere it returns 0).
bool python_interrupted() {
  py::gil_scoped_acquire gil;
  return PyErr_CheckSignals() != 0;
}

// ---- options

// Text of one value as the command line would spell it.
std::string value_text(py::handle v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  return py::str(v).cast<std::string>();  // int, float, NumPy scalars: the shortest round trip
}

bool is_sequence(py::handle v) {
  return !py::isinstance<py::str>(v) && !py::isinstance<py::bytes>(v) &&
         (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v) || py::isinstance<py::array>(v));
}

std::string flag_name(const std::string& keyword) {
  std::string n = keyword;
  std::replace(n.begin(), n.end(), '_', '-');
  return n;
}

bool is_flag(const CLI::Option& opt) { return opt.get_expected_max() == 0; }

bool flag_value(py::handle value, const std::string& keyword) {
  if (!py::isinstance<py::bool_>(value) && !py::isinstance(value, py::module_::import("numpy").attr("bool_")))
    throw InputError(keyword + ": expected True or False");
  return value.cast<bool>();
}

// A Python value as the option's command-line values: a number or string as itself; a sequence
// item by item, an item that is itself a sequence joined by ':' ((0, 0.8) -> "0:0.8", ("x", 0.1,
// 0.6) -> "x:0.1:0.6"). A list option without a delimiter (--clip) takes one value per item;
// the others one value, the items joined by ',' (--light-offset=5,0,0, --opacity-points=0:0,1:1).
std::vector<std::string> option_values(const CLI::Option& opt, py::handle value, const std::string& keyword) {
  std::vector<std::string> values;
  if (is_sequence(value)) {
    for (py::handle item : value) {
      if (is_sequence(item)) {
        std::string joined;
        for (py::handle part : item) joined += (joined.empty() ? "" : ":") + value_text(part);
        values.push_back(joined);
      } else {
        values.push_back(value_text(item));
      }
    }
    if (values.empty()) throw InputError(keyword + ": empty sequence");
  } else {
    values.push_back(value_text(value));
  }
  if (opt.get_items_expected_max() > 1 && opt.get_delimiter() == '\0') return values;
  std::string joined;
  for (const auto& v : values) joined += (joined.empty() ? "" : ",") + v;
  return {joined};
}

// A scene dict as scene-file JSON, its values spelled as keywords are (the file reader takes
// strings, booleans and arrays of strings), so a dict takes what the keywords take.
std::string scene_json(const CLI::App& app, const py::dict& scene) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, value] : scene) {
    const std::string name = key.cast<std::string>();
    const CLI::Option* opt = app.get_option_no_throw("--" + name);
    if (!opt || value.is_none()) {  // unknown: left to the reader's message
      j[name] = nlohmann::json::parse(py::module_::import("json").attr("dumps")(value).cast<std::string>());
    } else if (is_flag(*opt)) {
      j[name] = flag_value(value, name);
    } else {
      const auto values = option_values(*opt, value, name);
      j[name] = values.size() == 1 && !is_sequence(value) ? nlohmann::json(values[0]) : nlohmann::json(values);
    }
  }
  return j.dump();
}

// A CLI11 command like the executable's subcommand, with its options' storage.
struct Command {
  CLI::App app;
  app::VolumeOptions volume;
  app::DeviceOptions device;
  app::RenderOptions render;
  app::SceneFileOptions scene_file;
  app::RenderRunOptions run;  // render's outputs: accepted in a scene (a --dump-scene), not used
  std::string diff;           // compare
  std::vector<double> tolerance;
  app::BenchConfig bench;  // bench
  std::string bench_json;
  std::set<std::string> keywords;  // long flag names the Python call takes as keywords
};

std::set<std::string> names_of(const CLI::App& app) {
  std::set<std::string> s;
  for (const CLI::Option* o : app.get_options({}))
    if (!o->get_lnames().empty()) s.insert(o->get_lnames()[0]);
  return s;
}

enum class Kind { render, compare, bench, volume, device, encode };

// Builds the command for `kind` and feeds it the keywords, then the scene (dict or path).
std::unique_ptr<Command> parse(Kind kind, const py::dict& kwargs, const py::object& scene = py::none(),
                               const std::vector<std::string>& extra_args = {}) {
  auto c = std::make_unique<Command>();
  CLI::App& app = c->app;
  app.allow_windows_style_options(false);
  if (kind == Kind::volume) {
    app::add_volume_options(app, c->volume);
    c->keywords = names_of(app);
    c->keywords.erase("volume");  // load()'s path
  } else if (kind == Kind::device) {
    app::add_device_options(app, c->device);
    c->keywords = names_of(app);
  } else {
    app::add_render_options(app, c->render);
    c->keywords = names_of(app);
    if (kind == Kind::encode) c->keywords = {"gamma", "background", "alpha", "bit-depth", "exr-type"};
    app::add_volume_options(app, c->volume);
    app::add_device_options(app, c->device);
    app::add_scene_file_options(app, c->scene_file);
    std::set<std::string> before = names_of(app);
    if (kind == Kind::render || kind == Kind::encode) app::add_render_run_options(app, c->run);
    if (kind == Kind::compare) {
      app::add_compare_options(app, c->diff, c->tolerance);
      c->keywords.insert({"platform", "device", "tolerance", "diff"});  // diff: the viewer's heat map
    }
    if (kind == Kind::bench) {
      app::add_bench_options(app, c->bench, c->bench_json);
      for (const auto& n : names_of(app))
        if (!before.count(n) && n != "json") c->keywords.insert(n);
    }
  }
  std::vector<std::string> args = extra_args;
  for (const auto& [key, value] : kwargs) {
    const std::string keyword = key.cast<std::string>();
    const std::string name = flag_name(keyword);
    CLI::Option* opt = app.get_option_no_throw("--" + name);
    if (!opt || !c->keywords.count(name)) {
      std::string hint = kind == Kind::volume ? " (keywords are the CLI's volume and file options with underscores)"
                                              : " (keywords are the CLI's long render flags with underscores; volume "
                                                "input, outputs, frames, orbit and sequence are not among them)";
      throw InputError("unknown keyword '" + keyword + "'" + hint);
    }
    if (value.is_none()) continue;  // None: the default
    if (is_flag(*opt)) {
      if (flag_value(value, keyword)) args.push_back("--" + name);
      continue;
    }
    for (const auto& v : option_values(*opt, value, keyword)) args.push_back("--" + name + "=" + v);
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes the vector last argument first
  app.parse(args);
  if (!scene.is_none()) {
    const bool volume_given = kind != Kind::volume;
    if (py::isinstance<py::dict>(scene)) {
      std::istringstream in(scene_json(app, scene));
      app::apply_scene_json(app, in, "scene", volume_given);
    } else {
      const std::string path = py::module_::import("os").attr("fspath")(scene).cast<std::string>();
      std::ifstream in(path);
      if (!in) throw InputError(path + ": cannot open scene file");
      app::apply_scene_json(app, in, path, volume_given);
    }
  }
  return c;
}

py::object to_python(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }
py::object to_python(const nlohmann::ordered_json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::tuple vec3(glm::vec3 v) { return py::make_tuple(v.x, v.y, v.z); }

py::dict encode_dict(const EncodeOptions& e) {
  return py::dict("gamma"_a = e.gamma, "background"_a = vec3(e.background), "alpha"_a = e.alpha,
                  "bit_depth"_a = e.bit_depth, "exr_type"_a = e.exr_type == ExrType::float32 ? "float" : "half");
}

// ---- volumes

struct PyVolume {
  std::shared_ptr<const Volume> v;
};

// dtype of a NumPy array as the loaders' element type.
std::optional<DType> dtype_of(const py::dtype& d) {
  const char kind = d.kind();
  const auto size = d.itemsize();
  if (kind == 'f') return size == 4 ? std::optional(DType::float32) : size == 8 ? std::optional(DType::float64) : std::nullopt;
  if (kind == 'u') return size == 1 ? std::optional(DType::uint8) : size == 2 ? std::optional(DType::uint16) : size == 4 ? std::optional(DType::uint32) : std::nullopt;
  if (kind == 'i') return size == 1 ? std::optional(DType::int8) : size == 2 ? std::optional(DType::int16) : size == 4 ? std::optional(DType::int32) : std::nullopt;
  return std::nullopt;
}

// A 3-D NumPy array as a stored grid named `what` (its element type and x-fastest bytes).
StoredGrid grid_of_array(const std::string& what, const py::object& array, const LoadOptions& o) {
  py::module_ np = py::module_::import("numpy");
  py::array a = np.attr("asarray")(array);
  if (a.ndim() != 3) {
    throw InputError(what + ": expected a 3-D array indexed [z, y, x], got " + std::to_string(a.ndim()) +
                     "-D, shape " + py::repr(py::getattr(a, "shape")).cast<std::string>());
  }
  const auto type = dtype_of(a.dtype());
  if (!type)
    throw InputError(what + ": array dtype " + py::str(a.dtype()).cast<std::string>() +
                     " is not one of float32, float64, uint8, int8, uint16, int16, uint32, int32 "
                     "(convert it with .astype(numpy.float32))");
  StoredGrid g;
  g.name = what;
  g.format = "numpy";
  g.dtype = *type;
  // NumPy's [z, y, x] in C order is x fastest: the volume's own storage order.
  g.dims = {int(std::min<py::ssize_t>(a.shape(2), 1 << 30)), int(std::min<py::ssize_t>(a.shape(1), 1 << 30)),
            int(std::min<py::ssize_t>(a.shape(0), 1 << 30))};
  checked_voxel_count(what, a.shape(2), a.shape(1), a.shape(0), o.limits);  // before any copy
  // C order and native byte order (a Fortran-ordered, strided or big-endian array is copied).
  py::array c = np.attr("ascontiguousarray")(a, "dtype"_a = a.dtype().attr("newbyteorder")("="));
  g.bytes.resize(size_t(c.nbytes()));
  std::memcpy(g.bytes.data(), c.data(), g.bytes.size());
  return g;
}

PyVolume make_volume(const py::object& array, const std::array<double, 3>& spacing, const std::array<double, 3>& origin,
                     const std::optional<std::array<double, 2>>& range, bool as_stored, const std::string& world,
                     std::optional<float> nan_as, unsigned long long max_voxels, const py::object& channels) {
  const std::string what = "volrender.Volume";
  if (world != "normalized" && world != "physical") throw InputError(what + ": world must be 'normalized' or 'physical'");
  if (range && as_stored) throw InputError(what + ": range and as_stored exclude each other");
  LoadOptions o;
  o.limits.max_voxels = size_t(max_voxels);
  o.world = world == "physical" ? WorldUnits::physical : WorldUnits::normalized;
  o.range = range;
  o.nan_as = nan_as;
  StoredGrid g = grid_of_array(what, array, o);
  g.spacing = {spacing[0], spacing[1], spacing[2]};
  g.origin = {origin[0], origin[1], origin[2]};
  g.values_are_densities = as_stored;
  // Channels (docs/media.md): the density's shape, their values kept as stored.
  std::vector<std::pair<std::string, StoredGrid>> extra;
  if (!channels.is_none()) {
    if (!py::isinstance<py::dict>(channels)) throw InputError(what + ": channels must be a dict {name: array}");
    for (const auto& [key, value] : channels.cast<py::dict>()) {
      if (!py::isinstance<py::str>(key)) throw InputError(what + ": channels: every name must be a str");
      const std::string name = key.cast<std::string>();
      StoredGrid c = grid_of_array(what + ": channel '" + name + "'", py::reinterpret_borrow<py::object>(value), o);
      if (c.dims != g.dims)
        throw InputError(what + ": channel '" + name + "' has shape (" + std::to_string(c.dims.z) + ", " + std::to_string(c.dims.y) +
                         ", " + std::to_string(c.dims.x) + "), the density (" + std::to_string(g.dims.z) + ", " +
                         std::to_string(g.dims.y) + ", " + std::to_string(g.dims.x) + ")");
      c.spacing = g.spacing;
      c.origin = g.origin;
      extra.emplace_back(name, std::move(c));
    }
  }
  py::gil_scoped_release nogil;
  return PyVolume{std::make_shared<const Volume>(volume_from_memory(std::move(g), o, std::move(extra)))};
}

PyVolume load(const py::object& path, const py::dict& kwargs) {
  std::vector<std::string> extra;
  if (!path.is_none()) extra.push_back("--volume=" + py::module_::import("os").attr("fspath")(path).cast<std::string>());
  auto c = parse(Kind::volume, kwargs, py::none(), extra);
  // A VDB file's colour grid where it has one: the classifier is not known yet (docs/media.md).
  c->volume.read_color = true;
  py::gil_scoped_release nogil;
  return PyVolume{std::make_shared<const Volume>(c->volume.load())};
}

// Values on the volume's grid as a [z, y, x] float32 array (a copy).
py::array_t<float> zyx_array(const Volume& v, const std::vector<float>& values) {
  py::array_t<float> out({size_t(v.dims.z), size_t(v.dims.y), size_t(v.dims.x)});
  std::memcpy(out.mutable_data(), values.data(), values.size() * sizeof(float));
  return out;
}

py::array_t<float> densities(const PyVolume& pv) { return zyx_array(*pv.v, pv.v->density); }

py::dict channel_arrays(const PyVolume& pv) {
  py::dict d;
  for (const vr::Channel& c : pv.v->channels) d[py::str(c.name)] = zyx_array(*pv.v, c.values);
  return d;
}

py::array_t<float> channel_array(const PyVolume& pv, const std::string& name) {
  const vr::Channel* c = pv.v->find_channel(name);
  if (!c) throw InputError("volrender.Volume: no channel named '" + name + "' (channels: " + pv.v->channel_names() + ")");
  return zyx_array(*pv.v, c->values);
}

// ---- images

py::array_t<float> to_array(const Image& img) {
  py::array_t<float> out({size_t(img.height), size_t(img.width), size_t(4)});
  std::memcpy(out.mutable_data(), img.pixels.data(), img.pixels.size() * sizeof(glm::vec4));
  return out;
}

Image from_array(const py::object& image) {
  py::array a = py::module_::import("numpy").attr("asarray")(image);
  if (a.ndim() != 3 || a.shape(2) != 4 || a.shape(0) < 1 || a.shape(1) < 1 || a.dtype().kind() != 'f')
    throw InputError("expected an (H, W, 4) float RGBA image (premultiplied linear, as render returns), got shape " +
                     py::repr(py::getattr(a, "shape")).cast<std::string>() + " of " + py::str(a.dtype()).cast<std::string>());
  py::array_t<float, py::array::c_style | py::array::forcecast> f(a);
  Image img(int(a.shape(1)), int(a.shape(0)));
  std::memcpy(img.pixels.data(), f.data(), img.pixels.size() * sizeof(glm::vec4));
  return img;
}

// The depth of an (H, W) image: None, or an (H, W) float array (Image.depth) as float32.
std::vector<float> depth_from_array(const py::object& depth, const Image& img) {
  if (depth.is_none()) return {};
  py::array a = py::module_::import("numpy").attr("asarray")(depth);
  if (a.ndim() != 2 || a.shape(0) != img.height || a.shape(1) != img.width || a.dtype().kind() != 'f')
    throw InputError("expected the image's depth as an (" + std::to_string(img.height) + ", " + std::to_string(img.width) +
                     ") float array, got shape " + py::repr(py::getattr(a, "shape")).cast<std::string>() + " of " +
                     py::str(a.dtype()).cast<std::string>());
  py::array_t<float, py::array::c_style | py::array::forcecast> f(a);
  return std::vector<float>(f.data(), f.data() + img.pixels.size());
}

py::object depth_to_array(const Image& img) {
  if (img.depth.empty()) return py::none();
  py::array_t<float> out({size_t(img.height), size_t(img.width)});
  std::memcpy(out.mutable_data(), img.depth.data(), img.depth.size() * sizeof(float));
  return std::move(out);
}

EncodeOptions encode_options(const py::dict& encode) { return parse(Kind::encode, encode)->render.encode_options(); }

// ---- the renderer

struct PyRenderer {
  std::unique_ptr<Session> session;
};

PyRenderer make_renderer(const py::object& platform, const py::object& device, const std::string& backend) {
  py::dict kw("backend"_a = backend, "platform"_a = platform.is_none() ? platform : py::str(platform),
              "device"_a = device.is_none() ? device : py::str(device));
  auto c = parse(Kind::device, kw);
  py::gil_scoped_release nogil;
  return PyRenderer{std::make_unique<Session>(c->device)};
}

py::tuple render(PyRenderer& r, const PyVolume& volume, const py::object& scene, const py::dict& options,
                 const py::object& depth) {
  auto c = parse(Kind::render, options, scene);
  // Set before validation, as `render` sets it for --depth or an .exr --out: the combinations
  // depth cannot have (backward compositing, ...) are refused with the CLI's messages.
  c->render.settings.depth = flag_value(depth, "depth");
  const app::ResolvedRender rr = app::resolve_for(*volume.v, c->render);
  const EncodeOptions enc = c->render.encode_options();
  Image img;
  {
    py::gil_scoped_release nogil;
    img = r.session->render(volume.v, rr.settings, rr.camera);
  }
  return py::make_tuple(to_array(img), encode_dict(enc), depth_to_array(img));
}

py::object bench(PyRenderer& r, const PyVolume& volume, const py::object& scene, const py::dict& options) {
  auto c = parse(Kind::bench, options, scene);
  const app::ResolvedRender rr = app::resolve_for(*volume.v, c->render);
  nlohmann::json scene_json = nlohmann::json::parse(c->app.config_to_str(true, false));
  nlohmann::json j;
  {
    py::gil_scoped_release nogil;
    j = r.session->bench(*volume.v, rr.settings, rr.camera, c->bench, std::move(scene_json));
  }
  return to_python(j);
}

py::object compare(const PyVolume& volume, const py::object& scene, const py::dict& options) {
  auto c = parse(Kind::compare, options, scene);
  const app::ResolvedRender rr = app::resolve_for(*volume.v, c->render);
  c->render.encode_options();  // checks the output keywords, as the CLI's compare does
  nlohmann::ordered_json j;
  {
    py::gil_scoped_release nogil;
    j = compare_backends(c->device, *volume.v, rr.settings, rr.camera, app::tolerance_from(c->tolerance), c->diff);
  }
  return to_python(j);
}

py::list devices() {
  py::list out;
  for (const auto& d : cl::list_devices_or_throw()) {
    py::dict e("platform_index"_a = d.platform_index, "platform"_a = d.platform_name, "platform_vendor"_a = d.platform_vendor,
               "device_index"_a = d.device_index, "name"_a = d.name, "vendor"_a = d.vendor, "type"_a = d.type_name(),
               "version"_a = d.version, "driver"_a = d.driver_version, "compute_units"_a = d.compute_units,
               "global_memory_mib"_a = double(d.global_mem) / 1048576.0,
               "max_allocation_mib"_a = double(d.max_alloc) / 1048576.0, "max_work_group_size"_a = d.max_work_group_size);
    e["image3d_max"] = d.image_support ? py::object(py::make_tuple(d.image3d_max[0], d.image3d_max[1], d.image3d_max[2]))
                                       : py::object(py::none());
    out.append(e);
  }
  return out;
}

// ---- the viewer (volrender.view): the render command's option table and its --dump-scene

// A command with the options `volrender render` has (add_scene_args + the run options), each
// option tagged with the group that added it, so the viewer builds its controls from the CLI's
// own table and writes the CLI's scene file.
struct SceneCommand {
  Command c;
  std::map<std::string, std::string> group;  // long name -> volume, device, render, scene, run
};

std::unique_ptr<SceneCommand> scene_command() {
  auto s = std::make_unique<SceneCommand>();
  CLI::App& app = s->c.app;
  app.allow_windows_style_options(false);
  auto tag = [&](const char* group) {
    for (const auto& n : names_of(app))
      if (!s->group.count(n)) s->group[n] = group;
  };
  app::add_volume_options(app, s->c.volume);
  tag("volume");
  app::add_device_options(app, s->c.device);
  tag("device");
  app::add_render_options(app, s->c.render);
  tag("render");
  app::add_scene_file_options(app, s->c.scene_file);
  tag("scene");
  app::add_render_run_options(app, s->c.run);
  tag("run");
  return s;
}

py::list option_table() {
  auto s = scene_command();
  py::list out;
  for (const CLI::Option* o : s->c.app.get_options({})) {
    if (o->get_lnames().empty()) continue;
    const std::string& name = o->get_lnames()[0];
    std::vector<std::string> excludes;
    for (const CLI::Option* e : o->get_excludes())
      if (!e->get_lnames().empty()) excludes.push_back(e->get_lnames()[0]);
    out.append(py::dict("name"_a = name, "group"_a = s->group[name], "help"_a = o->get_description(),
                        "default"_a = o->get_default_str(), "type"_a = o->get_type_name(), "flag"_a = is_flag(*o),
                        "expected"_a = o->get_expected_max(), "items"_a = o->get_items_expected_max(),
                        "delimiter"_a = std::string(o->get_delimiter() ? 1 : 0, o->get_delimiter()),
                        "excludes"_a = excludes));
  }
  return out;
}

// The JSON `render --scene` reads and `render --dump-scene` writes for a scene dict of volume and
// render keys (a dict as Renderer.render takes it), checked as the CLI checks it: the options'
// validators, and with a volume the render's resolution (camera, limits) and output options.
std::string dump_scene(const py::dict& scene, const py::object& volume) {
  auto s = scene_command();
  std::istringstream in(scene_json(s->c.app, scene));
  app::apply_scene_json(s->c.app, in, "scene", false);
  if (!volume.is_none()) app::resolve_for(*volume.cast<const PyVolume&>().v, s->c.render);
  s->c.render.encode_options();
  return s->c.app.config_to_str(true, false);
}

PyObject* new_exception(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  PyObject* e = PyErr_NewExceptionWithDoc((std::string("volrender.") + name).c_str(), doc, bases.ptr(), nullptr);
  if (!e) throw py::error_already_set();
  m.add_object(name, py::handle(e));
  return e;
}

}  // namespace
}  // namespace vr::python

namespace {

// volrender.Volume: construction from arrays, its grid, source and channels.
void bind_volume(py::module_& m) {
  using namespace vr::python;
  py::class_<PyVolume>(m, "Volume",
                       "A volume from a 3-D NumPy array indexed [z, y, x] (float32, float64, uint8, int8, uint16, "
                       "int16, uint32 or int32; any memory order). spacing and origin are (x, y, z); values map "
                       "min..max to [0, 1] unless range=(lo, hi) (a clamped window) or as_stored=True. "
                       "channels={name: array} adds named channels of the same shape, their values kept as stored "
                       "(float32; docs/media.md). Immutable.")
      .def(py::init(&make_volume), "array"_a, "spacing"_a = std::array<double, 3>{1, 1, 1},
           "origin"_a = std::array<double, 3>{0, 0, 0}, "range"_a = py::none(), "as_stored"_a = false,
           "world"_a = "normalized", "nan_as"_a = py::none(), "max_voxels"_a = vr::VolumeLimits{}.max_voxels,
           "channels"_a = py::none())
      .def_property_readonly("shape", [](const PyVolume& v) { return py::make_tuple(v.v->dims.z, v.v->dims.y, v.v->dims.x); })
      .def_property_readonly("dims", [](const PyVolume& v) { return py::make_tuple(v.v->dims.x, v.v->dims.y, v.v->dims.z); })
      .def_property_readonly("spacing", [](const PyVolume& v) { return vec3(v.v->spacing); })
      .def_property_readonly("origin", [](const PyVolume& v) { return vec3(v.v->origin); })
      .def_property_readonly("box_min", [](const PyVolume& v) { return vec3(v.v->box_min()); })
      .def_property_readonly("box_max", [](const PyVolume& v) { return vec3(v.v->box_max()); })
      .def_property_readonly("source", [](const PyVolume& pv) {
        const vr::VolumeSource& s = pv.v->source;
        return py::dict("name"_a = s.name, "format"_a = s.format, "dtype"_a = s.dtype,
                        "spacing"_a = py::make_tuple(s.file_spacing.x, s.file_spacing.y, s.file_spacing.z),
                        "origin"_a = py::make_tuple(s.file_origin.x, s.file_origin.y, s.file_origin.z),
                        "range"_a = py::make_tuple(s.raw_min, s.raw_max), "mapping"_a = s.mapping);
      })
      .def("densities", &densities, "The mapped float32 densities, indexed [z, y, x] (a copy).")
      .def("channels", &channel_arrays, "Every channel as {name: float32 array indexed [z, y, x]}, values as stored (copies).")
      .def("channel", &channel_array, "name"_a, "One channel's float32 values, indexed [z, y, x] (a copy); InputError if none.")
      .def("color", [](const PyVolume& pv) -> py::object {
        const vr::Volume& v = *pv.v;
        if (v.color.empty()) return py::none();
        py::array_t<float> out({size_t(v.dims.z), size_t(v.dims.y), size_t(v.dims.x), size_t(3)});
        std::memcpy(out.mutable_data(), v.color.data(), v.color.size() * sizeof(glm::vec3));
        return std::move(out);
      }, "A .vdb's RGB `color` grid as float32 [z, y, x, 3] (a copy), or None.")
      .def_property_readonly("channel_names", [](const PyVolume& pv) {
        py::list names;
        for (const vr::Channel& c : pv.v->channels) names.append(c.name);
        return names;
      })
      .def("__repr__", [](const PyVolume& pv) {
        const auto& v = *pv.v;
        return "<volrender.Volume " + std::to_string(v.dims.x) + "x" + std::to_string(v.dims.y) + "x" +
               std::to_string(v.dims.z) + " (x, y, z) from " + v.source.name + ", " + v.source.mapping + ">";
      });

}

// volrender.Renderer's core: the device or reference session, its caches and counters.
void bind_renderer(py::module_& m) {
  using namespace vr::python;
  py::class_<PyRenderer>(m, "Renderer", "The device (or the reference backend) and its caches; see volrender.Renderer.")
      .def(py::init(&make_renderer), "platform"_a = py::none(), "device"_a = py::none(), "backend"_a = "opencl")
      .def("_render", &render)
      .def("_bench", &bench)
      .def_property_readonly("backend", [](const PyRenderer& r) { return r.session->reference() ? "reference" : "opencl"; })
      .def_property_readonly("device", [](const PyRenderer& r) -> py::object {
        const vr::cl::DeviceInfo* d = r.session->device();
        if (!d) return py::none();
        return py::dict("name"_a = d->name, "platform"_a = d->platform_name, "type"_a = d->type_name(),
                        "platform_index"_a = d->platform_index, "device_index"_a = d->device_index);
      })
      .def_property_readonly("counters", [](const PyRenderer& r) {
        const Counters c = r.session->counters();
        return py::dict("renders"_a = c.renders, "volume_uploads"_a = c.volume_uploads, "programs"_a = c.programs);
      })
      .def_property_readonly("last_times", [](const PyRenderer& r) {
        const vr::FrameTimes t = r.session->last_times();
        return py::dict("upload_ms"_a = t.upload_ms, "light_volume_ms"_a = t.light_volume_ms,
                        "leap_codes_ms"_a = t.leap_codes_ms, "preintegration_ms"_a = t.preintegration_ms,
                        "kernel_ms"_a = t.kernel_ms, "readback_ms"_a = t.readback_ms,
                        "tiles"_a = t.tiles, "primary_samples"_a = t.primary_samples, "shadow_samples"_a = t.shadow_samples);
      });

}

// Loading, comparing, the option table, scene dumps, devices, and image encoding.
void bind_functions(py::module_& m) {
  using namespace vr::python;
  m.def("_load", &load);
  m.def("_compare", &compare);
  m.def("_option_table", &option_table);
  m.def("_dump_scene", &dump_scene, "scene"_a, "volume"_a = py::none());
  m.def("devices", &devices, "Every OpenCL platform's devices, as `volrender devices` lists them.");
  m.def("_save", [](const py::object& image, const std::string& path, const py::dict& encode, const py::object& depth) {
    vr::Image img = from_array(image);
    img.depth = depth_from_array(depth, img);  // an .exr's Z channel
    const vr::EncodeOptions enc = encode_options(encode);
    py::gil_scoped_release nogil;
    vr::write_image(path, img, enc);
  });
  m.def("_save_depth", [](const py::object& image, const std::string& path, const py::object& depth) {
    if (depth.is_none()) throw vr::InputError("the image has no depth: render it with depth=True");
    vr::Image img = from_array(image);
    img.depth = depth_from_array(depth, img);
    py::gil_scoped_release nogil;
    vr::write_depth_pfm(path, img);  // the file `render --depth` writes
  });
  m.def("_encode", [](const py::object& image, const py::dict& encode, const std::string& format) {
    const vr::Image img = from_array(image);
    const vr::EncodeOptions enc = encode_options(encode);
    std::string bytes;
    {
      py::gil_scoped_release nogil;
      bytes = vr::encode_image(img, enc, format);
    }
    return py::bytes(bytes);
  });
}

}  // namespace

PYBIND11_MODULE(_volrender, m) {
  using namespace vr::python;
  m.doc() = "volrender's C++ core (use the volrender package)";
  m.attr("__version__") = VOLRENDER_VERSION;
  g_error = new_exception(m, "Error", py::make_tuple(py::handle(PyExc_Exception)), "A volrender error: the CLI's one-line message; .exit_code is the CLI's exit status.");
  py::handle base(g_error);
  g_input_error = new_exception(m, "InputError", py::make_tuple(base, py::handle(PyExc_ValueError)), "Bad option, array or file (CLI exit 2).");
  g_no_device = new_exception(m, "NoDeviceError", py::make_tuple(base, py::handle(PyExc_RuntimeError)), "No OpenCL platform or device, or not the one asked for (CLI exit 3).");
  g_kernel_build = new_exception(m, "KernelBuildError", py::make_tuple(base, py::handle(PyExc_RuntimeError)), "An OpenCL kernel failed to build; .log holds the build log (CLI exit 4).");
  g_device_limit = new_exception(m, "DeviceLimitError", py::make_tuple(base, py::handle(PyExc_MemoryError)), "The device cannot hold the volume or image (CLI exit 5).");
  py::register_exception_translator(translate);
  vr::set_interrupt_poll(python_interrupted);

  bind_volume(m);
  bind_renderer(m);
  bind_functions(m);
}
