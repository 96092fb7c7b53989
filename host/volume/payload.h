// Reading a grid's values once a header has been understood: raw, gzip/zlib or ASCII data, in
// one file or split over several (NRRD and MetaImage file lists and "%d" patterns). Sizes are
// checked against the header before anything large is allocated or read.
#pragma once
#include <string>
#include <vector>

#include "volume/grid.h"

namespace vr::io {

enum class Encoding { raw, gzip /* gzip or zlib stream, detected */, ascii };

struct PayloadFile {
  std::string path;
  long long start = 0;  // where this file's data section begins (after an attached header)
};

struct PayloadSpec {
  std::string what;  // the header the user named: first in every message
  std::vector<PayloadFile> files;  // read in order, each holding an equal share of the values
  Encoding encoding = Encoding::raw;
  bool big_endian = false;
  long long line_skip = 0;  // per file, from its start
  long long byte_skip = 0;  // per file, after the line skip; -1: the data is the file's last bytes
  bool trailing_allowed = false;  // VTK: other arrays follow the one read
};

// Allocates grid.bytes for grid.dims and grid.dtype (the voxel count must have been checked)
// and fills it in the host's byte order. Throws InputError for a missing file, truncated or
// oversized data, a corrupt stream, or an ASCII value that is not a number of the type.
// With `region`, only the box it chooses is kept (grid.region, grid.whole_dims): one raw file
// is read row by row at its offsets, one compressed stream is decoded whole but kept slice by
// slice; several files or text are read whole and cropped.
void read_payload(const PayloadSpec& spec, StoredGrid& grid, const RegionChooser& region = {});

// How a detached header names its data: one file, a list of files, or a printf-like pattern
// with min, max and step. subdim: the number of leading axes each file holds (0 = default).
struct DataFileSpec {
  enum class Kind { single, list, pattern } kind = Kind::single;
  std::string name;  // file name or pattern
  long long min = 0, max = 0, step = 1;
  int subdim = 0;
};
DataFileSpec parse_data_file_spec(const std::string& what, const std::string& value);

// The files of a data file spec (`listed`: the names following a LIST), relative to the
// header's folder, checked to split the grid's voxels evenly.
std::vector<PayloadFile> resolve_data_files(const std::string& what, const DataFileSpec& spec,
                                            const std::vector<std::string>& listed, const glm::ivec3& dims);

}  // namespace vr::io
