// Bounds-checked little-endian reads of a VDB file's headers (host/volume/vdb/layout.cpp), from
// the file itself or from its bytes in memory. No OpenVDB header: the checks run before the
// libraries see the file.
#pragma once
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>

#include "util/error.h"
#include "volume/header_io.h"

namespace vr::vdb {

// Where ByteReader reads: a file itself (a .vdb: only its headers are read, each grid's tree is
// skipped by the offsets in its descriptor, so a multi-gigabyte frame costs kilobytes here) or
// bytes already in memory (a .nvdb, which NanoVDB reads whole anyway).
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) : path_(path) {
    long long size = 0;
    in_ = io::open_input(path, path, size);
    size_ = size_t(size);
  }
  size_t size() const { return size_; }
  void read(size_t at, size_t n, char* out) {
    if (at != pos_) {
      in_.clear();
      in_.seekg(std::streamoff(at));
    }
    if (!in_.read(out, std::streamsize(n))) throw InputError(path_ + ": read error");
    pos_ = at + n;
  }

 private:
  const std::string& path_;
  std::ifstream in_;
  size_t size_ = 0, pos_ = 0;
};

class MemoryBytes {
 public:
  explicit MemoryBytes(const std::string& bytes) : bytes_(bytes) {}
  size_t size() const { return bytes_.size(); }
  void read(size_t at, size_t n, char* out) const { std::memcpy(out, bytes_.data() + at, n); }

 private:
  const std::string& bytes_;
};

// Little-endian reads, each bounds-checked against the file's size (OpenVDB writes host order;
// every platform it supports is little-endian).
template <class Bytes>
class ByteReader {
 public:
  ByteReader(const std::string& path, Bytes& bytes) : path_(path), bytes_(bytes) {}
  size_t offset() const { return pos_; }
  size_t size() const { return bytes_.size(); }
  void seek(size_t at, const char* what) {
    if (at > bytes_.size()) fail(std::string(what) + " points past the end of the file (truncated?)");
    pos_ = at;
  }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    bytes_.read(pos_, sizeof(T), reinterpret_cast<char*>(&v));
    pos_ += sizeof(T);
    return v;
  }
  // n raw bytes.
  std::string bytes(size_t n, const char* what) {
    need(n, what);
    std::string s(n, '\0');
    if (n > 0) bytes_.read(pos_, n, &s[0]);
    pos_ += n;
    return s;
  }
  // OpenVDB's strings: uint32 length, then the bytes.
  std::string string(const char* what, uint32_t max_length = 1u << 20) {
    const uint32_t n = get<uint32_t>(what);
    if (n > max_length) fail(std::string(what) + " claims " + std::to_string(n) + " bytes (corrupted?)");
    return bytes(n, what);
  }
  void skip(uint64_t n, const char* what) {
    need(n, what);
    pos_ += size_t(n);
  }
  [[noreturn]] void fail(const std::string& message) const { throw InputError(path_ + ": " + message); }

 private:
  void need(uint64_t n, const char* what) const {
    if (n > bytes_.size() - pos_) fail(std::string("truncated in ") + what);
  }
  const std::string& path_;
  Bytes& bytes_;
  size_t pos_ = 0;
};

}  // namespace vr::vdb
