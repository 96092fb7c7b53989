// A persistent cache of compiled OpenCL program binaries for drivers without one of their own
// (PoCL has POCL_CACHE_DIR, most GPU drivers nothing), keyed by SHA-256 of program text, options
// and device identity. Entries are validated before the driver sees them and every failure reads
// as "no entry", so the cache can save a build but never break one (README: "Kernel binary cache").
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nettle/sha2.h>

namespace vr::cl {

struct DeviceInfo;

using Digest = std::array<std::uint8_t, 32>;

// Where entries live: $VOLRENDER_CACHE_DIR, else $XDG_CACHE_HOME/volrender/kernels, else
// $HOME/.cache/volrender/kernels. "" means the cache is off: VOLRENDER_CACHE_DIR=off, or neither
// HOME nor XDG_CACHE_HOME is set. An empty variable counts as unset (as in the XDG spec), so
// VOLRENDER_CACHE_DIR= gives the default location, not "off".
std::string program_cache_dir();

// What the key knows of the device: platform name and version, device name and version, driver
// version. A driver update changes it, so binaries of an older compiler are never loaded.
std::string device_identity(const DeviceInfo& device);

// SHA-256 over a format tag and the length-prefixed identity, options and source.
Digest program_cache_key(std::string_view device_identity, std::string_view options, std::string_view source);

std::string to_hex(const Digest& digest);

// <dir>/<64 hex digits of key>.bin
std::string cache_entry_path(const std::string& dir, const Digest& key);

// One entry file: an 88-byte little-endian header (magic "VRCLBIN\0", format version, header
// size, payload size, key, SHA-256 of the payload) followed by the driver's binary.
struct CacheEntry {
  Digest key{};
  std::vector<unsigned char> binary;
};

// The entry at `path`, or nullopt when it is missing, unreadable, truncated or corrupt. The caller
// compares the key (a file renamed, copied or colliding under another name is then ignored).
std::optional<CacheEntry> read_cache_entry(const std::string& path);

// Writes atomically (a temporary file in the same directory, then rename), creating directories
// as needed, so concurrent runs and crashes leave either the old entry or the new one. Returns
// false on any failure (read-only directory, full disk, ...); never throws.
bool write_cache_entry(const std::string& path, const CacheEntry& entry) noexcept;

namespace internal {

// Streaming SHA-256 (nettle's): the key must be strong, a collision would load the wrong kernels.
class Sha256 {
 public:
  Sha256() noexcept;
  void update(const void* data, std::size_t bytes) noexcept;
  Digest finish() noexcept;  // once

 private:
  sha256_ctx ctx_;
};

Digest sha256(std::string_view data) noexcept;

}  // namespace internal
}  // namespace vr::cl
