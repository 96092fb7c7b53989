// Loading volumes from files (format chosen by extension or magic) and from procedural specs,
// with the value mapping and world placement applied.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "volume/grid.h"
#include "volume/volume.h"

namespace vr {

// Headerless raw input (`--dims --dtype --endian --spacing --header-bytes`).
struct RawOptions {
  std::optional<std::array<long long, 3>> dims;
  std::string dtype;            // uint8|int8|uint16|int16|uint32|int32|float32|float64; empty = not given
  std::string endian = "little";
  std::optional<std::array<double, 3>> spacing;
  long long header_bytes = 0;
};

// A further channel to read with the volume (--channel, docs/media.md): `file` read with the
// volume's own file options, or, with no file, the float grid `name` of the volume's own
// .vdb/.nvdb file.
struct ChannelSpec {
  std::string name;
  std::string file;  // empty: a grid of the volume's VDB file
};

struct LoadOptions {
  VolumeLimits limits;
  WorldUnits world = WorldUnits::normalized;
  std::optional<float> nan_as;               // replace NaN/Inf by this value instead of rejecting
  std::optional<std::array<double, 2>> range;  // window LO,HI mapped to [0,1] (clamped)
  RawOptions raw;
  uint32_t seed = 1;  // procedural volumes
  // OpenVDB/NanoVDB input: the grid to read (empty: "density", else the only scalar grid), and
  // the index box to read it over (inclusive; none: its active bounding box).
  std::string grid;
  std::optional<std::array<int, 6>> index_box;
  // Read only the region this chooses (volrender-mpi --distribute bricks: one brick and its
  // ghost layers); the grid then carries region and whole_dims, and volume_from_grid() places
  // the region where it lies in the whole grid's world box. Raw and compressed single-file
  // payloads and VDB grids are read by region; other layouts are read whole and cropped.
  RegionChooser region;
  // Further channels, in this order (docs/media.md): stored values, on the density's grid.
  std::vector<ChannelSpec> channels;
  // OpenVDB/NanoVDB input: also read the vec3 grid `color` into Volume::color where the file has
  // one (--classifier media asks for it).
  bool read_color = false;
};

// What a volume file carries besides its density: the channels LoadOptions::channels names (in
// that order) and the colour grid (LoadOptions::read_color).
struct StoredExtras {
  std::vector<Channel> channels;
  std::vector<glm::vec3> color;
};

// Loads a volume file; throws InputError naming the file and the problem. The entry point:
// load_stored_grid() then volume_from_grid().
Volume load_volume_file(const std::string& path, const LoadOptions& options);

// Reads a file as stored. The format: headerless raw when options.raw has dims or dtype, else by
// extension (.bin .nrrd .nhdr .mhd .mha .vtk .vdb .nvdb), else by content (magic or a consistent .bin
// header). Spacing and origin are checked, NaN/Inf rejected or replaced (check_finite).
// With `extras`, the channels and colour the options ask for are read too; without, asking for
// any is an InputError (the caller does not carry them). Channels are not read by region.
StoredGrid load_stored_grid(const std::string& path, const LoadOptions& options, StoredExtras* extras = nullptr);

// Throws InputError (naming `what`) unless `name` can name a channel: [A-Za-z0-9_.-]+, not
// "density" and not among `taken`.
void check_channel_name(const std::string& what, const std::string& name, const std::vector<Channel>& taken);

// A channel from a stored grid that must lie on the density's grid: the same dims, spacing and
// origin (file units) as `density`, else InputError naming `what` and what differs. Its values
// as stored (converted to float32), never mapped.
Channel channel_from_grid(const std::string& name, const std::string& what, const StoredGrid& grid, const StoredGrid& density);

// Densities from stored values: options.range as a clamped window if given, else the values as
// stored for the report's .bin (grid.values_are_densities), else min..max -> [0,1]. Fills
// `source` (mapping included) and places the volume in the world.
Volume volume_from_grid(const StoredGrid& grid, const LoadOptions& options);

// A time series rendered as one sequence of frames. Reads every file once first, so that a bad
// one fails before any frame is written, and requires the first one's grid (dims, spacing and
// origin) of all. `window` is the window to load each of them with, so that the frames share one
// mapping and a series does not flicker: options.range if given; none when every file holds
// densities as stored (.bin, VDB); else the min..max over all files (none if they are all
// constant). A series of VDB files (all or none) need only share voxel size and transform: each
// frame is read over `index_box`, options.index_box if given, else the union of the files'
// active boxes, so they share one grid after all.
struct SequencePlan {
  std::optional<std::array<double, 2>> window;
  std::optional<std::array<int, 6>> index_box;
};
SequencePlan plan_sequence(const std::vector<std::string>& paths, const LoadOptions& options);

// A grid made in memory (the Python module's NumPy arrays), checked as a file's is (spacing,
// origin, NaN/Inf per options.nan_as) and mapped by volume_from_grid(); `channels` (name, grid)
// become its channels through channel_from_grid(), checked the same way.
Volume volume_from_memory(StoredGrid grid, const LoadOptions& options,
                          std::vector<std::pair<std::string, StoredGrid>> channels = {});

// The report's `.bin` layout: int32 nx,ny,nz; float32 Lx,Ly,Lz; nx*ny*nz float32 densities,
// x fastest, little endian; spacing Lx/(nx-1) on every axis, as the report's loader does.
Volume load_bin(const std::string& path, const LoadOptions& options);

// Rejects NaN/Inf (with their count) or replaces them when options.nan_as is set.
void check_finite(std::vector<float>& values, const std::string& what, const LoadOptions& options);
void check_finite(StoredGrid& grid, const LoadOptions& options);  // float grids; names grid.name

}  // namespace vr
