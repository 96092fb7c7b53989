// Volume writers for `volrender convert`: NRRD keeps the stored values and type, spacing and
// origin; the report's `.bin` holds the densities as rendered. Outputs are written atomically
// (temporary file + rename), so a failure leaves no partial file.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "volume/grid.h"
#include "volume/volume.h"

namespace vr {

// `.nrrd`: header and data in one file. `.nhdr`: the header, and the data next to it in
// `<stem>.raw` (or `<stem>.raw.gz`) named by its "data file" field. Little-endian. `key_values`
// become NRRD key/value lines (`key:=value`; a key must not hold ":=", neither may hold a line
// break: InputError).
using NrrdKeyValues = std::vector<std::pair<std::string, std::string>>;
void write_nrrd(const std::string& path, const StoredGrid& grid, bool gzip, const NrrdKeyValues& key_values = {});

// The report's `.bin`. It has one spacing and no origin: anisotropic spacing is refused with an
// InputError, the origin is dropped.
void write_bin(const std::string& path, const Volume& volume);

}  // namespace vr
