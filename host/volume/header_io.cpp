// Bounded header reading, strict number parsing and input file checks for the loaders.
#include "volume/header_io.h"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "util/error.h"

namespace vr::io {

namespace {
bool is_space(int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }
}  // namespace

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && is_space(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && is_space(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> split_ws(const std::string& s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_space(static_cast<unsigned char>(s[i]))) ++i;
    const size_t b = i;
    while (i < s.size() && !is_space(static_cast<unsigned char>(s[i]))) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

bool starts_with(const std::string& s, const std::string& prefix) { return s.compare(0, prefix.size(), prefix) == 0; }

std::string excerpt(const std::string& s, size_t max_chars) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (const char ch : s) {
    if (out.size() >= max_chars) return out + "...";
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7F) {
      out.push_back(ch);
    } else {
      out += "\\x";
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  return out;
}

long long parse_int(const std::string& what, const std::string& field, const std::string& text) {
  const std::string t = trim(text);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0') throw InputError(what + ": " + field + ": '" + excerpt(t) + "' is not an integer");
  if (errno == ERANGE) throw InputError(what + ": " + field + ": " + excerpt(t) + " is out of range");
  return v;
}

double parse_real(const std::string& what, const std::string& field, const std::string& text) {
  const std::string t = trim(text);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0') throw InputError(what + ": " + field + ": '" + excerpt(t) + "' is not a number");
  return v;  // out-of-range values become +-inf and fail the caller's finiteness checks
}

std::array<long long, 3> parse_ints3(const std::string& what, const std::string& field, const std::string& text) {
  const auto t = split_ws(text);
  if (t.size() != 3) throw InputError(what + ": " + field + ": expected 3 integers, got '" + excerpt(trim(text)) + "'");
  return {parse_int(what, field, t[0]), parse_int(what, field, t[1]), parse_int(what, field, t[2])};
}

std::array<double, 3> parse_reals3(const std::string& what, const std::string& field, const std::string& text) {
  const auto t = split_ws(text);
  if (t.size() != 3) throw InputError(what + ": " + field + ": expected 3 numbers, got '" + excerpt(trim(text)) + "'");
  return {parse_real(what, field, t[0]), parse_real(what, field, t[1]), parse_real(what, field, t[2])};
}

std::string describe_file(const std::string& what, const std::string& path) {
  return path == what ? what : what + ": data file '" + excerpt(path, 1000) + "'";
}

std::ifstream open_input(const std::string& what, const std::string& path, long long& size) {
  namespace fs = std::filesystem;
  const std::string where = describe_file(what, path);
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(where + ": cannot open: no such file");
  if (fs::is_directory(st)) throw InputError(where + ": cannot read: it is a directory");
  if (!fs::is_regular_file(st)) throw InputError(where + ": cannot read: not a regular file");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(where + ": cannot open: " + (errno ? std::strerror(errno) : "unreadable"));
  const auto bytes = fs::file_size(path, ec);
  if (ec) throw InputError(where + ": cannot read its size");
  size = static_cast<long long>(bytes);
  return in;
}

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash + 1);
}

std::string resolve_path(const std::string& dir, const std::string& name) {
  if (name.empty() || name[0] == '/') return name;
  return dir + name;
}

HeaderReader::HeaderReader(const std::string& path) : path_(path), in_(open_input(path, path, size_)) {}

bool HeaderReader::next_line(std::string& line) {
  line.clear();
  std::streambuf* buf = in_.rdbuf();
  int c = buf->sbumpc();
  if (c == std::char_traits<char>::eof()) return false;
  while (c != std::char_traits<char>::eof()) {
    ++offset_;
    if (c == '\n') break;
    if (line.size() >= kMaxLine)
      throw InputError(path_ + ": header line " + std::to_string(line_ + 1) + " is longer than " +
                       std::to_string(kMaxLine) + " bytes (binary data where a header was expected?)");
    line.push_back(char(c));
    c = buf->sbumpc();
  }
  if (!line.empty() && line.back() == '\r') line.pop_back();
  ++line_;
  return true;
}

std::string HeaderReader::peek(size_t n) {
  std::string s(n, '\0');
  in_.clear();
  in_.seekg(offset_);
  in_.read(&s[0], std::streamsize(n));
  s.resize(size_t(in_.gcount()));
  in_.clear();
  in_.seekg(offset_);
  return s;
}

bool HeaderReader::skip_tokens(long long count) {
  std::streambuf* buf = in_.rdbuf();
  const int eof = std::char_traits<char>::eof();
  for (long long k = 0; k < count; ++k) {
    int c = buf->sbumpc();
    while (c != eof && is_space(c)) {
      ++offset_;
      if (c == '\n') ++line_;
      c = buf->sbumpc();
    }
    if (c == eof) return false;
    while (c != eof && !is_space(c)) {
      ++offset_;
      c = buf->sbumpc();
    }
    if (c != eof) {
      ++offset_;
      if (c == '\n') ++line_;
    }
  }
  return true;
}

void HeaderReader::seek(long long offset) {
  in_.clear();
  in_.seekg(offset);
  offset_ = offset;
}

}  // namespace vr::io
