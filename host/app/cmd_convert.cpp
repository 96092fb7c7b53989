// `volrender convert IN OUT`: any readable volume to NRRD (.nrrd/.nhdr: the stored values and
// type, spacing and origin, raw or gzip), to the report's .bin or to OpenVDB .vdb (both: the
// densities as rendered). `--procedural NAME[:N]` instead of IN writes a procedural volume (its
// float32 densities, spacing and origin as `info` reports them).
// The output format is checked before reading, and nothing is written unless all succeeds.
#include <cstdio>
#include <cstring>
#include <memory>
#include <utility>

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
  std::string input;   // IN; VolumeOptions::volume_file only once it is known to be the input
  std::string output;  // OUT or --out
  std::string encoding = "raw";
  double vdb_tolerance = 0;
};

// A procedural volume as NRRD stores it: its float32 densities, spacing and origin in its own
// units (those `info` prints), so that reading the file back gives the same volume.
StoredGrid stored_grid_of(const Volume& v) {
  StoredGrid g;
  g.name = v.source.name;
  g.format = v.source.format;
  g.dtype = DType::float32;
  g.dims = v.dims;
  g.spacing = v.source.file_spacing;
  g.origin = v.source.file_origin;
  g.values_are_densities = true;
  g.bytes.resize(v.density.size() * sizeof(float));
  std::memcpy(g.bytes.data(), v.density.data(), g.bytes.size());
  return g;
}

void write_procedural(const std::string& out, const Volume& v, bool to_nrrd, bool to_vdb, bool gzip, double tolerance) {
  if (to_nrrd) write_nrrd(out, stored_grid_of(v), gzip);
  else if (to_vdb) write_vdb(out, v, tolerance);
  else write_bin(out, v);
  std::printf("wrote %s: %s %dx%dx%d, procedural %s, densities %s\n", out.c_str(),
              to_nrrd ? "NRRD float32" : to_vdb ? "OpenVDB float grid 'density'" : ".bin float32", v.dims.x, v.dims.y,
              v.dims.z, v.source.name.c_str(), v.source.mapping.c_str());
}
}  // namespace

void add_convert_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("convert", "Convert a volume file (or a procedural volume) to NRRD (.nrrd, .nhdr), the report's .bin or OpenVDB (.vdb)");
  auto opt = std::make_shared<ConvertOptions>();
  cmd->add_option("IN", opt->input, "input volume file (none with --procedural)");
  auto* out_positional = cmd->add_option("OUT", opt->output, "output file: .nrrd, .nhdr (+ .raw data file), .bin or .vdb");
  cmd->add_option("--out", opt->output, "the output file, instead of OUT")->excludes(out_positional);
  auto* encoding = cmd->add_option("--encoding", opt->encoding, "NRRD data encoding")
                       ->check(CLI::IsMember({"raw", "gzip"}))
                       ->capture_default_str();
  auto* tolerance = cmd->add_option("--vdb-tolerance", opt->vdb_tolerance,
                                    ".vdb output: voxels with |density| at most this stay inactive (background 0)")
                        ->check(CLI::NonNegativeNumber)
                        ->capture_default_str();
  auto* proc = add_procedural_options(*cmd, opt->volume);
  for (CLI::Option* file_only : add_volume_file_options(*cmd, opt->volume)) file_only->excludes(proc);
  cmd->callback([opt, encoding, tolerance] {
    // CLI11 fills IN first: with --procedural and no --out, the one file given is the output.
    const bool procedural = !opt->volume.procedural.empty();
    if (procedural && !opt->input.empty() && opt->output.empty()) std::swap(opt->input, opt->output);
    if (procedural && !opt->input.empty())
      throw InputError("convert --procedural takes no input file: give only the output (OUT or --out)");
    if (!procedural && opt->input.empty()) throw InputError("convert needs an input file IN or --procedural NAME[:N]");
    if (opt->output.empty()) throw InputError("convert needs an output file (OUT or --out)");
    opt->volume.volume_file = opt->input;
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
    if (procedural) {
      write_procedural(out, opt->volume.load(), to_nrrd, to_vdb, opt->encoding == "gzip", opt->vdb_tolerance);
      return;
    }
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
