// The per-format readers behind load_stored_grid(). Each parses its header, checks every value
// (dims against options.limits before allocating), and reads the data through io::read_payload.
#pragma once
#include <string>

#include "volume/grid.h"
#include "volume/load.h"

namespace vr::formats {

StoredGrid read_bin(const std::string& path, const LoadOptions& options);        // load.cpp
StoredGrid read_raw(const std::string& path, const LoadOptions& options);        // load.cpp
StoredGrid read_nrrd(const std::string& path, const LoadOptions& options);       // nrrd.cpp
StoredGrid read_metaimage(const std::string& path, const LoadOptions& options);  // metaimage.cpp
StoredGrid read_vtk(const std::string& path, const LoadOptions& options);        // vtk.cpp
// VDB: with `extras`, also the grids LoadOptions::channels names without a file (in that order)
// and the colour grid, resampled onto the density's voxels (vdb/grid.h resample_extras).
StoredGrid read_vdb(const std::string& path, const LoadOptions& options, StoredExtras* extras = nullptr);   // vdb/openvdb_read.cpp
StoredGrid read_nvdb(const std::string& path, const LoadOptions& options, StoredExtras* extras = nullptr);  // vdb/nanovdb_read.cpp

}  // namespace vr::formats
