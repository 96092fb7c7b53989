// Helpers the loaders share to read text headers safely: bounded line reads, strict number
// parsing, and opening input files with one clear message per failure. Every error is an
// InputError whose message starts with the file the user named.
#pragma once
#include <array>
#include <fstream>
#include <string>
#include <vector>

namespace vr::io {

std::string trim(const std::string& s);
std::string lower(std::string s);
std::vector<std::string> split_ws(const std::string& s);
bool starts_with(const std::string& s, const std::string& prefix);
// File content fit for a one-line message: control and non-ASCII bytes as \xNN, cut to
// `max_chars` with "...".
std::string excerpt(const std::string& s, size_t max_chars = 60);

// Strict parsers: the whole text must be one number. `what` names the file, `field` the header
// field, both for the message.
long long parse_int(const std::string& what, const std::string& field, const std::string& text);
double parse_real(const std::string& what, const std::string& field, const std::string& text);
// Exactly three whitespace-separated numbers.
std::array<long long, 3> parse_ints3(const std::string& what, const std::string& field, const std::string& text);
std::array<double, 3> parse_reals3(const std::string& what, const std::string& field, const std::string& text);

// How messages name a file: "x.nrrd", or "x.nhdr: data file 'x.raw'" for a file a header names.
std::string describe_file(const std::string& what, const std::string& path);

// Opens a regular file for binary reading and returns its size. `what` is the file the user
// named (the header, for a detached data file); messages start with describe_file().
std::ifstream open_input(const std::string& what, const std::string& path, long long& size);

std::string directory_of(const std::string& path);  // "" for a bare file name
// `name` relative to `dir` (kept as it is when absolute).
std::string resolve_path(const std::string& dir, const std::string& name);

// Reads a text header line by line with bounded line lengths, so that binary data or a file
// without line breaks cannot make it allocate without limit.
class HeaderReader {
 public:
  static constexpr size_t kMaxLine = 64 * 1024;
  explicit HeaderReader(const std::string& path);
  // The next line without its "\n" or "\r\n"; false at the end of the file.
  bool next_line(std::string& line);
  // The next n bytes (fewer at the end of the file), without consuming them.
  std::string peek(size_t n);
  // Skips `count` whitespace-separated tokens (ASCII arrays); false if the file ends first.
  bool skip_tokens(long long count);
  void seek(long long offset);
  long long offset() const { return offset_; }
  long long file_size() const { return size_; }
  int line_number() const { return line_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  long long size_ = 0;  // before in_: the constructor sets it while opening in_
  std::ifstream in_;
  long long offset_ = 0;
  int line_ = 0;
};

}  // namespace vr::io
