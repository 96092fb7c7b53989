// The layout checks of .vdb and .nvdb files: our own bounds checks on every length and offset a
// file's headers give, before OpenVDB or NanoVDB trust them (see host/volume/vdb/layout.cpp).
// No OpenVDB or NanoVDB types here: openvdb_read.cpp includes this without NanoVDB, and
// layout.cpp compiles without OpenVDB's grid headers.
#pragma once
#include <cstdint>
#include <string>

namespace vr::vdb {

// Whether OpenVDB knows a grid type name (openvdb::GridBase::isRegistered, passed in by the
// reader so that layout.cpp need not include OpenVDB's grid headers).
using GridTypeKnown = bool (*)(const std::string& type);

// Walks a .vdb file's header, metadata and grid descriptors (io/Archive.cc, io/GridDescriptor.cc
// of OpenVDB 10), reading those headers only (the trees are skipped by the descriptors'
// offsets), and refuses (InputError naming the file) anything OpenVDB would read out of bounds
// or allocate absurdly for.
void check_vdb_layout(const std::string& path, GridTypeKnown type_known);

// NanoVDB: every segment header and grid record (nanovdb/util/IO.h) of the file's bytes, before
// NanoVDB reads them. (Each grid's node tables and checksum: check_nano_grid, nanovdb_read.cpp.)
void check_nvdb_layout(const std::string& path, const std::string& file_bytes);

}  // namespace vr::vdb
