// Shared option definitions and the volume loading they drive.
#include "app/options.h"

#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstdio>

#include "reference/reference_backend.h"
#include "render/device_backend.h"
#include "util/error.h"
#include "volume/default_scene.h"
#include "volume/procedural.h"
#include "volume/vdb.h"

namespace vr::app {

cl::DeviceInfo DeviceOptions::select() const {
  cl::DeviceSelector s = selector;
  s.fill_from_environment();
  return cl::select_device(s);
}

void require_finite_numbers(CLI::App& app) {
  // CLI11 names the type of every float/double option (scalars, lists, optionals) "FLOAT", so one
  // loop covers all of them, including options added to the commands later.
  static const CLI::Validator finite(
      [](std::string& text) -> std::string {
        errno = 0;
        char* end = nullptr;
        const long double v = std::strtold(text.c_str(), &end);
        if (end == text.c_str()) return {};  // not a number at all: CLI11's conversion reports it
        if (!std::isfinite(v) || std::fabs(v) > FLT_MAX) return "'" + text + "' is not a finite number";
        return {};
      },
      "FINITE");
  for (CLI::Option* opt : app.get_options({}))
    if (opt->get_type_name().find("FLOAT") != std::string::npos) opt->check(finite);
  for (CLI::App* sub : app.get_subcommands({})) require_finite_numbers(*sub);
}

std::unique_ptr<Backend> make_backend(const DeviceOptions& options) { return std::move(choose_backend(options).backend); }

ChosenBackend choose_backend(const DeviceOptions& options) {
  ChosenBackend chosen;
  if (options.reference()) {
    chosen.backend = std::make_unique<reference::ReferenceBackend>();
  } else {
    std::unique_ptr<DeviceBackend> device = make_device_backend(options);
    chosen.device = device.get();
    chosen.backend = std::move(device);
  }
  return chosen;
}

std::unique_ptr<DeviceBackend> make_device_backend(const DeviceOptions& options) {
  return std::make_unique<DeviceBackend>(options.select());
}

void add_device_options(CLI::App& cmd, DeviceOptions& opt) {
  cmd.add_option("--backend", opt.backend, "opencl (a device) or reference (scalar C++ on the host)")
      ->check(CLI::IsMember({"opencl", "reference"}))
      ->capture_default_str();
  cmd.add_option("--platform", opt.selector.platform,
                 "OpenCL platform: index, or substring of its name/vendor (env VOLRENDER_PLATFORM)");
  cmd.add_option("--device", opt.selector.device,
                 "OpenCL device: index within the platform, or substring of its name (env VOLRENDER_DEVICE)");
}

void add_volume_options(CLI::App& cmd, VolumeOptions& opt) {
  auto* file = cmd.add_option("--volume", opt.volume_file, "volume file (.bin, .nrrd/.nhdr, .mhd/.mha, .vtk, .vdb, .nvdb, or headerless raw with --dims/--dtype; see docs/formats.md)");
  auto* proc = add_procedural_options(cmd, opt);
  file->excludes(proc);
  cmd.add_option("--world", opt.world, "world units: normalized (longest side 1) or physical (the file's units)")
      ->check(CLI::IsMember({"normalized", "physical"}))
      ->capture_default_str();
  // A file's layout and value mapping mean nothing to a procedural volume: say so rather than
  // ignore them (--range on --procedural used to render unmapped values without a word).
  for (CLI::Option* file_only : add_volume_file_options(cmd, opt)) file_only->excludes(proc);
  // Here, not among the file options: `convert` writes one grid and takes none.
  cmd.add_option("--channel", opt.channel,
                 "another channel on the volume's grid, NAME=FILE (stored values, the volume's dims and placement), "
                 "or NAME: the grid of that name of a .vdb/.nvdb volume (repeatable; docs/media.md)")
      ->excludes(proc);
}

CLI::Option* add_procedural_options(CLI::App& cmd, VolumeOptions& opt) {
  auto* proc = cmd.add_option("--procedural", opt.procedural, "procedural volume NAME[:N]: plume, sphere, marschner-lobb, linear");
  cmd.add_option("--seed", opt.seed, "seed of procedural volumes")->capture_default_str();
  return proc;
}

std::vector<CLI::Option*> add_volume_file_options(CLI::App& cmd, VolumeOptions& opt) {
  std::vector<CLI::Option*> file_only = {
      cmd.add_option("--dims", opt.dims, "raw input: X,Y,Z")->delimiter(',')->expected(3),
      cmd.add_option("--dtype", opt.dtype, "raw input: element type")
          ->check(CLI::IsMember({"uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"})),
      cmd.add_option("--endian", opt.endian, "raw input: byte order")->check(CLI::IsMember({"little", "big"}))->capture_default_str(),
      cmd.add_option("--spacing", opt.spacing, "raw input: SX,SY,SZ")->delimiter(',')->expected(3),
      cmd.add_option("--header-bytes", opt.header_bytes, "raw input: bytes to skip")->check(CLI::NonNegativeNumber),
      cmd.add_option("--range", opt.range, "map values LO,HI to densities [0,1] (clamped)")->delimiter(',')->expected(2),
      cmd.add_option("--nan-as", opt.nan_as, "replace NaN/Inf values by V instead of rejecting the file"),
      cmd.add_option("--grid", opt.grid, "OpenVDB/NanoVDB input: the grid to read (default: density, else the only scalar grid)"),
      cmd.add_option("--vdb-box", opt.vdb_box,
                     "OpenVDB/NanoVDB input: read this index box I0,J0,K0,I1,J1,K1 (inclusive) instead of the active "
                     "bounding box (a --sequence of VDB files: instead of the union of their boxes)")
          ->delimiter(',')
          ->expected(6),
  };
  // Procedural volumes obey the voxel limit too.
  cmd.add_option("--max-voxels", opt.max_voxels, "refuse volumes with more voxels than this")->capture_default_str()->check(CLI::PositiveNumber);
  return file_only;
}

LoadOptions VolumeOptions::load_options() const {
  LoadOptions o;
  o.limits.max_voxels = size_t(max_voxels);
  o.world = world == "physical" ? WorldUnits::physical : WorldUnits::normalized;
  o.nan_as = nan_as;
  if (range.size() == 2) o.range = std::array<double, 2>{range[0], range[1]};
  if (dims.size() == 3) o.raw.dims = std::array<long long, 3>{dims[0], dims[1], dims[2]};
  o.raw.dtype = dtype;
  o.raw.endian = endian;
  if (spacing.size() == 3) o.raw.spacing = std::array<double, 3>{spacing[0], spacing[1], spacing[2]};
  o.raw.header_bytes = header_bytes;
  o.seed = seed;
  o.grid = grid;
  if (vdb_box.size() == 6) {
    for (int a = 0; a < 3; ++a)
      if (vdb_box[size_t(a)] > vdb_box[size_t(a + 3)])
        throw InputError("--vdb-box I0,J0,K0,I1,J1,K1: each minimum must be at most its maximum");
    o.index_box = std::array<int, 6>{vdb_box[0], vdb_box[1], vdb_box[2], vdb_box[3], vdb_box[4], vdb_box[5]};
  }
  for (const std::string& c : channel) {
    const size_t eq = c.find('=');
    o.channels.push_back(eq == std::string::npos ? ChannelSpec{c, ""} : ChannelSpec{c.substr(0, eq), c.substr(eq + 1)});
    if (eq != std::string::npos && o.channels.back().file.empty()) throw InputError("--channel " + c + ": FILE is empty (NAME=FILE)");
  }
  o.read_color = read_color;
  return o;
}

VolumeOptions VolumeOptions::for_render(const RenderSettings& settings) const {
  VolumeOptions o = *this;
  if (settings.classifier != Classifier::media) return o;
  o.read_color = true;
  const std::string& emission = settings.media.emission;
  bool given = false;
  for (const std::string& c : channel) given = given || c.substr(0, c.find('=')) == emission;
  if (!emission.empty() && !given && is_vdb_path(volume_file)) o.channel.push_back(emission);
  return o;
}

Volume VolumeOptions::load() const {
  const LoadOptions o = load_options();
  if (!volume_file.empty()) return load_volume_file(volume_file, o);
  if (!channel.empty()) throw InputError("--channel needs a --volume file (the default scene has no channels)");
  if (procedural.empty()) return load_default_scene(o);
  const std::string& spec_text = procedural;
  // Check the size from the spec before generating anything.
  const ProceduralSpec spec = parse_procedural_spec(spec_text);
  const long long n = spec.size;
  if (spec.name == "plume")
    checked_voxel_count("--procedural " + spec_text, n / 2, n, n / 2, o.limits);
  else
    checked_voxel_count("--procedural " + spec_text, n, n, n, o.limits);
  Volume v = make_procedural(spec_text, seed);
  place_in_world(v, o.world);
  return v;
}

}  // namespace vr::app
