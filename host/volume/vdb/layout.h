// The layout checks of .vdb and .nvdb files: our own bounds checks on every length and offset a
// file's headers give, before OpenVDB or NanoVDB trust them (see host/volume/vdb/layout.cpp).
#pragma once
#include <cstdint>
#include <string>

#include <nanovdb/NanoVDB.h>

namespace vr::vdb {

// Walks a .vdb file's header, metadata and grid descriptors (io/Archive.cc, io/GridDescriptor.cc
// of OpenVDB 10), reading those headers only (the trees are skipped by the descriptors'
// offsets), and refuses (InputError naming the file) anything OpenVDB would read out of bounds
// or allocate absurdly for.
void check_vdb_layout(const std::string& path);

// NanoVDB: every segment header and grid record (nanovdb/util/IO.h) of the file's bytes, before
// NanoVDB reads them.
void check_nvdb_layout(const std::string& path, const std::string& file_bytes);

// The node tables of a NanoVDB grid lie within its buffer, every child offset lands on a node of
// the next level, and its checksum (when it has one) covers the nodes. For T = float, double.
template <class T>
void check_nano_grid(const std::string& path, const nanovdb::NanoGrid<T>& grid, uint64_t buffer_size);

}  // namespace vr::vdb
