// The kernel binary cache: location, key, entry format with validation, atomic writes, and the
// SHA-256 that keys it.
#include "cl/program_cache.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "cl/runtime.h"

namespace vr::cl {
namespace {

constexpr char kMagic[8] = {'V', 'R', 'C', 'L', 'B', 'I', 'N', '\0'};
constexpr std::uint32_t kFormatVersion = 1;
constexpr std::size_t kHeaderBytes = 8 + 4 + 4 + 8 + 32 + 32;
// Far above any real program binary; a header claiming more is corrupt.
constexpr std::uint64_t kMaxPayloadBytes = std::uint64_t(1) << 30;

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// Little-endian fields, so the format does not depend on the host.
void put_u32(unsigned char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
void put_u64(unsigned char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<unsigned char>(v >> (8 * i));
}
std::uint32_t get_u32(const unsigned char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= std::uint32_t(p[i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= std::uint64_t(p[i]) << (8 * i);
  return v;
}

void hash_field(internal::Sha256& h, std::string_view field) {
  unsigned char length[8];
  put_u64(length, field.size());
  h.update(length, sizeof(length));
  h.update(field.data(), field.size());
}

Digest payload_digest(const std::vector<unsigned char>& binary) {
  internal::Sha256 h;
  h.update(binary.data(), binary.size());
  return h.finish();
}

}  // namespace

std::string program_cache_dir() {
  const std::string own = env("VOLRENDER_CACHE_DIR");
  if (own == "off") return "";
  if (!own.empty()) return own;
  // The XDG spec says a relative XDG_CACHE_HOME is invalid and must be ignored.
  const std::string xdg = env("XDG_CACHE_HOME");
  if (!xdg.empty() && xdg.front() == '/') return xdg + "/volrender/kernels";
  const std::string home = env("HOME");
  if (!home.empty()) return home + "/.cache/volrender/kernels";
  return "";
}

std::string device_identity(const DeviceInfo& d) {
  // One field per line: none of these strings contains a newline.
  return d.platform_name + "\n" + d.platform_version + "\n" + d.name + "\n" + d.version + "\n" + d.driver_version;
}

Digest program_cache_key(std::string_view device_identity, std::string_view options, std::string_view source) {
  // Length prefixes keep the fields apart ("a" + "bc" and "ab" + "c" hash differently); the tag
  // lets a future format change its keys.
  internal::Sha256 h;
  hash_field(h, "volrender program binary cache 1");
  hash_field(h, device_identity);
  hash_field(h, options);
  hash_field(h, source);
  return h.finish();
}

std::string to_hex(const Digest& digest) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  s.reserve(2 * digest.size());
  for (const auto b : digest) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

std::string cache_entry_path(const std::string& dir, const Digest& key) { return dir + "/" + to_hex(key) + ".bin"; }

std::optional<CacheEntry> read_cache_entry(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return std::nullopt;
  const std::streamoff file_bytes = in.tellg();
  if (file_bytes < std::streamoff(kHeaderBytes)) return std::nullopt;
  in.seekg(0);
  unsigned char header[kHeaderBytes];
  if (!in.read(reinterpret_cast<char*>(header), kHeaderBytes)) return std::nullopt;

  // Header: magic, version, header size, payload size matching the file's actual size.
  if (std::memcmp(header, kMagic, sizeof(kMagic)) != 0) return std::nullopt;
  if (get_u32(header + 8) != kFormatVersion || get_u32(header + 12) != kHeaderBytes) return std::nullopt;
  const std::uint64_t payload_bytes = get_u64(header + 16);
  if (payload_bytes > kMaxPayloadBytes || payload_bytes != std::uint64_t(file_bytes) - kHeaderBytes)
    return std::nullopt;

  // Payload, checked against its digest: a driver handed a damaged binary may crash, not fail.
  CacheEntry entry;
  std::memcpy(entry.key.data(), header + 24, 32);
  entry.binary.resize(payload_bytes);
  if (!in.read(reinterpret_cast<char*>(entry.binary.data()), std::streamsize(payload_bytes))) return std::nullopt;
  if (std::memcmp(payload_digest(entry.binary).data(), header + 56, 32) != 0) return std::nullopt;
  return entry;
}

bool write_cache_entry(const std::string& path, const CacheEntry& entry) noexcept {
  static std::atomic<unsigned> counter{0};
  std::string tmp;
  try {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    if (ec) return false;

    unsigned char header[kHeaderBytes] = {};
    std::memcpy(header, kMagic, sizeof(kMagic));
    put_u32(header + 8, kFormatVersion);
    put_u32(header + 12, kHeaderBytes);
    put_u64(header + 16, entry.binary.size());
    std::memcpy(header + 24, entry.key.data(), 32);
    std::memcpy(header + 56, payload_digest(entry.binary).data(), 32);

    // A name no other process or thread uses, in the same directory so that rename is atomic.
    // No fsync: an entry cut short by a power loss fails validation and is rebuilt.
    const auto ticks = std::chrono::steady_clock::now().time_since_epoch().count();
    tmp = path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++) + "." +
          std::to_string(ticks);
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return false;
    bool ok = std::fwrite(header, 1, kHeaderBytes, f) == kHeaderBytes &&
              std::fwrite(entry.binary.data(), 1, entry.binary.size(), f) == entry.binary.size();
    ok = (std::fclose(f) == 0) && ok;  // a full disk may show only at close
    if (ok && std::rename(tmp.c_str(), path.c_str()) == 0) return true;
  } catch (...) {
    // Out of memory or a filesystem exception: the cache is an optimisation, give up quietly.
  }
  if (!tmp.empty()) std::remove(tmp.c_str());
  return false;
}

// SHA-256 from nettle (Debian's nettle-dev), behind the small interface the key and payload
// checks use.
namespace internal {

Sha256::Sha256() noexcept { sha256_init(&ctx_); }

void Sha256::update(const void* data, std::size_t bytes) noexcept {
  sha256_update(&ctx_, bytes, static_cast<const std::uint8_t*>(data));
}

Digest Sha256::finish() noexcept {
  Digest out{};
  sha256_digest(&ctx_, SHA256_DIGEST_SIZE, out.data());
  return out;
}

Digest sha256(std::string_view data) noexcept {
  Sha256 h;
  h.update(data.data(), data.size());
  return h.finish();
}

}  // namespace internal
}  // namespace vr::cl
