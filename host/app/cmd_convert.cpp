// `volrender convert IN OUT`: any readable volume to NRRD (.nrrd/.nhdr: the stored values and
// type, spacing and origin, raw or gzip), to the report's .bin or to OpenVDB .vdb (both: the
// densities as rendered).
// The output format is checked before reading, and nothing is written unless all succeeds.
#include <cstdio>
#include <memory>

#include "app/commands.h"
#include "app/options.h"
#include "util/error.h"
#include "util/path.h"
#include "volume/header_io.h"
#include "volume/vdb.h"
#include "volume/write.h"

namespace vr::app {

namespace {
struct ConvertOptions {
  VolumeOptions volume;
  std::string output;
  std::string encoding = "raw";
  double vdb_tolerance = 0;
};
}  // namespace

void add_convert_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("convert", "Convert a volume file to NRRD (.nrrd, .nhdr), the report's .bin or OpenVDB (.vdb)");
  auto opt = std::make_shared<ConvertOptions>();
  cmd->add_option("IN", opt->volume.volume_file, "input volume file")->required();
  cmd->add_option("OUT", opt->output, "output file: .nrrd, .nhdr (+ .raw data file), .bin or .vdb")->required();
  auto* encoding = cmd->add_option("--encoding", opt->encoding, "NRRD data encoding")
                       ->check(CLI::IsMember({"raw", "gzip"}))
                       ->capture_default_str();
  auto* tolerance = cmd->add_option("--vdb-tolerance", opt->vdb_tolerance,
                                    ".vdb output: voxels with |density| at most this stay inactive (background 0)")
                        ->check(CLI::NonNegativeNumber)
                        ->capture_default_str();
  add_volume_file_options(*cmd, opt->volume);
  cmd->callback([opt, encoding, tolerance] {
    const std::string& out = opt->output;
    const std::string ext = lower_extension(out);
    const bool to_nrrd = ext == "nrrd" || ext == "nhdr";
    const bool to_vdb = ext == "vdb";
    if (!to_nrrd && !to_vdb && ext != "bin")
      throw InputError(out + ": unknown output format" + (ext.empty() ? std::string() : " '." + ext + "'") +
                       " (supported: .nrrd, .nhdr, .bin, .vdb)");
    if (!to_vdb && tolerance->count() > 0) throw InputError("--vdb-tolerance applies to .vdb output only");
    if (!to_nrrd && encoding->count() > 0) throw InputError("--encoding applies to NRRD output only");
    if (to_nrrd && !opt->volume.range.empty())
      throw InputError("--range applies to .bin output only: NRRD keeps the stored values");
    const LoadOptions load = opt->volume.load_options();
    const StoredGrid grid = load_stored_grid(opt->volume.volume_file, load);
    if (to_nrrd) {
      write_nrrd(out, grid, opt->encoding == "gzip");
      std::printf("wrote %s: NRRD %s %dx%dx%d, %s\n", out.c_str(), dtype_name(grid.dtype), grid.dims.x, grid.dims.y,
                  grid.dims.z, opt->encoding.c_str());
    } else if (to_vdb) {
      const Volume v = volume_from_grid(grid, load);
      write_vdb(out, v, opt->vdb_tolerance);
      std::printf("wrote %s: OpenVDB float grid 'density', index box 0,0,0,%d,%d,%d, densities %s\n", out.c_str(),
                  v.dims.x - 1, v.dims.y - 1, v.dims.z - 1, v.source.mapping.c_str());
    } else {
      const Volume v = volume_from_grid(grid, load);
      write_bin(out, v);
      std::printf("wrote %s: .bin float32 %dx%dx%d, densities %s\n", out.c_str(), v.dims.x, v.dims.y, v.dims.z,
                  v.source.mapping.c_str());
    }
  });
}

}  // namespace vr::app
