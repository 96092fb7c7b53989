// Command-line options shared by the subcommands: device choice and volume input.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cl/runtime.h"
#include "scene/backend.h"
#include "util/path.h"  // frame_path, for the commands that write frame series
#include "volume/load.h"

namespace vr {
class DeviceBackend;  // render/device_backend.h
}

namespace vr::app {

struct DeviceOptions {
  std::string backend = "opencl";
  cl::DeviceSelector selector;
  bool reference() const { return backend == "reference"; }
  // Picks the device (flags, then VOLRENDER_PLATFORM/VOLRENDER_DEVICE, then the default rule).
  cl::DeviceInfo select() const;
};

// The backend --backend chose: the selected OpenCL device, or the scalar reference. The one
// place where commands choose between them.
std::unique_ptr<Backend> make_backend(const DeviceOptions& options);

// make_backend()'s choice, with its device side for the callers that also use what only a
// device has (its volume layout, context, renderer and timings): typed where it is made, so no
// caller has to ask a Backend what it is.
struct ChosenBackend {
  std::unique_ptr<Backend> backend;
  DeviceBackend* device = nullptr;  // `backend` when it is the OpenCL one; nullptr for the reference
};
ChosenBackend choose_backend(const DeviceOptions& options);
// The selected OpenCL device's backend, for callers that refused --backend reference already.
std::unique_ptr<DeviceBackend> make_device_backend(const DeviceOptions& options);

struct VolumeOptions {
  std::string volume_file;
  std::string procedural;
  std::string world = "normalized";
  std::vector<long long> dims;
  std::string dtype;
  std::string endian = "little";
  std::vector<double> spacing;
  long long header_bytes = 0;
  std::vector<double> range;
  std::optional<float> nan_as;
  std::string grid;           // VDB: --grid NAME
  std::vector<int> vdb_box;   // VDB: --vdb-box I0,J0,K0,I1,J1,K1 (index box, inclusive)
  std::vector<std::string> channel;  // --channel NAME=FILE, or NAME (a grid of a .vdb/.nvdb volume)
  bool read_color = false;           // VDB: the `color` grid too (set by --classifier media)
  unsigned long long max_voxels = VolumeLimits{}.max_voxels;
  uint32_t seed = 1;
  LoadOptions load_options() const;
  // These options with what the render reads besides the density (docs/media.md): with
  // --classifier media, a VDB file's `color` grid, and its --emission channel from the VDB
  // file's grid of that name unless --channel gave it.
  VolumeOptions for_render(const RenderSettings& settings) const;
  // The file, the procedural volume, or the default scene (volume/default_scene.h).
  Volume load() const;
};

void add_device_options(CLI::App& cmd, DeviceOptions& opt);
// The one home of the finiteness rule for numbers given by the user: every floating-point option
// of every subcommand of `app` (command line and scene files, which feed the same options) is
// refused unless finite as a float, so "inf", "nan" or 1e39 exit 2 instead of rendering NaN.
// Call once, after every option is registered; options added later get it too only if they are
// registered before this call.
void require_finite_numbers(CLI::App& app);


// --volume or --procedural (neither: the default scene), --world, --seed, --channel, and the file
// options below.
void add_volume_options(CLI::App& cmd, VolumeOptions& opt);
// --procedural NAME[:N] and --seed (returns --procedural), for commands that take their input
// file otherwise (`convert IN`) and call add_volume_file_options themselves.
CLI::Option* add_procedural_options(CLI::App& cmd, VolumeOptions& opt);
// How a file is read and mapped: raw layout (--dims ...), --range, --nan-as, VDB --grid and
// --vdb-box, --max-voxels.
// Returns the options that apply to files only (all but --max-voxels).
std::vector<CLI::Option*> add_volume_file_options(CLI::App& cmd, VolumeOptions& opt);

}  // namespace vr::app
