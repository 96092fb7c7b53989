// Payload decoding (raw, gzip/zlib through zlib, ASCII) and detached data file lists.
#include "volume/payload.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>

#include <zlib.h>

#include "util/error.h"
#include "volume/header_io.h"

namespace vr::io {
namespace {

std::string values_text(size_t count, DType t) { return std::to_string(count) + " " + dtype_name(t) + " values"; }

// Skips `lines` lines from the current position; false if the file ends first.
bool skip_lines(std::istream& in, long long lines) {
  std::streambuf* buf = in.rdbuf();
  for (long long k = 0; k < lines; ++k) {
    int c;
    do c = buf->sbumpc();
    while (c != std::char_traits<char>::eof() && c != '\n');
    if (c == std::char_traits<char>::eof()) return false;
  }
  return true;
}

void read_raw(const std::string& at, std::istream& in, long long pos, unsigned char* dst, size_t count, DType t) {
  in.clear();
  in.seekg(pos);
  if (!in.read(reinterpret_cast<char*>(dst), std::streamsize(count * dtype_size(t)))) throw InputError(at + ": read error");
}

// Where inflated bytes go: all into one array, or (a region read) slice by slice into a buffer of
// which only the region's rows are kept. window(done) is the space for bytes from `done` on;
// filled(done) is called once the bytes before `done` have arrived.
struct WholeSink {
  unsigned char* dst;
  size_t need;
  std::pair<unsigned char*, size_t> window(size_t done) { return {dst + done, need - done}; }
  void filled(size_t) {}
};

struct RegionSink {
  glm::ivec3 dims;
  VoxelBox box;
  size_t esize;
  unsigned char* dst;  // box.dims() voxels
  std::vector<unsigned char> slice;  // one z slice of the whole grid
  std::pair<unsigned char*, size_t> window(size_t done) {
    const size_t at = done % slice.size();
    return {slice.data() + at, slice.size() - at};
  }
  void filled(size_t done) {
    if (done == 0 || done % slice.size() != 0) return;
    const int k = int(done / slice.size()) - 1;
    if (k < box.lo.z || k > box.hi.z) return;
    const size_t row = size_t(box.dims().x) * esize;
    unsigned char* out = dst + size_t(k - box.lo.z) * size_t(box.dims().y) * row;
    for (int j = box.lo.y; j <= box.hi.y; ++j, out += row)
      std::memcpy(out, slice.data() + (size_t(box.lo.x) + size_t(dims.x) * size_t(j)) * esize, row);
  }
};

// Inflates a gzip or zlib stream into exactly count values (into `sink`): a shorter or longer
// stream is an error.
template <class Sink>
void read_gzip(const std::string& at, std::istream& in, long long pos, Sink& sink, size_t count, DType t) {
  struct Inflater {
    z_stream zs{};
    bool ok = inflateInit2(&zs, 15 + 32) == Z_OK;  // 15 + 32: zlib or gzip header, detected
    ~Inflater() {
      if (ok) inflateEnd(&zs);
    }
  } inf;
  if (!inf.ok) throw InputError(at + ": cannot initialise zlib");
  z_stream& zs = inf.zs;
  in.clear();
  in.seekg(pos);
  const size_t need = count * dtype_size(t);
  size_t done = 0;
  std::vector<unsigned char> input(1 << 16);
  unsigned char scratch[64];
  bool eof = false;
  for (;;) {
    if (zs.avail_in == 0 && !eof) {
      in.read(reinterpret_cast<char*>(input.data()), std::streamsize(input.size()));
      const auto got = in.gcount();
      eof = got == 0;
      zs.next_in = input.data();
      zs.avail_in = uInt(got);
    }
    // Once the values are complete, inflate into scratch space: any output there is surplus.
    const bool surplus = done == need;
    const auto window = sink.window(done);
    zs.next_out = surplus ? scratch : window.first;
    zs.avail_out = surplus ? uInt(sizeof scratch) : uInt(std::min<size_t>(window.second, size_t(1) << 30));
    const uInt room = zs.avail_out;
    const int ret = inflate(&zs, Z_NO_FLUSH);
    const size_t produced = room - zs.avail_out;
    if (surplus && produced > 0)
      throw InputError(at + ": data size mismatch: the compressed data holds more than the " + std::to_string(need) +
                       " bytes (" + values_text(count, t) + ") the header gives (oversized)");
    if (!surplus) {
      done += produced;
      sink.filled(done);
    }
    if (ret == Z_STREAM_END) break;
    const bool stuck = eof && zs.avail_in == 0 && produced == 0;
    if (ret == Z_BUF_ERROR || (ret == Z_OK && stuck)) {
      if (stuck)
        throw InputError(at + ": truncated compressed data: the stream ends after " + std::to_string(done) + " of " +
                         std::to_string(need) + " bytes");
      continue;
    }
    if (ret != Z_OK)
      throw InputError(at + ": corrupt gzip/zlib data (" + std::string(zs.msg ? zs.msg : "zlib error " + std::to_string(ret)) + ")");
  }
  if (done < need)
    throw InputError(at + ": data size mismatch: the compressed data holds " + std::to_string(done) + " bytes, the header needs " +
                     std::to_string(need) + " (" + values_text(count, t) + ", truncated)");
}

template <class T>
void store_text_value(const std::string& at, const std::string& token, size_t index, DType t, unsigned char* dst) {
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (*end != '\0') throw InputError(at + ": value #" + std::to_string(index + 1) + " '" + excerpt(token) + "' is not a number");
  T out;
  if constexpr (std::is_integral_v<T>) {
    if (!(v == std::floor(v) && v >= double(std::numeric_limits<T>::lowest()) && v <= double(std::numeric_limits<T>::max())))
      throw InputError(at + ": value #" + std::to_string(index + 1) + " '" + excerpt(token) + "' is not a " + dtype_name(t) + " value");
    out = T(v);
  } else {
    // Finite values beyond the type's range become infinities (and then fail the NaN/Inf check).
    const double top = double(std::numeric_limits<T>::max());
    out = std::isfinite(v) && std::fabs(v) > top ? T(std::copysign(double(std::numeric_limits<T>::infinity()), v)) : T(v);
  }
  std::memcpy(dst + index * sizeof(T), &out, sizeof(T));
}

void read_ascii(const std::string& at, std::istream& in, long long pos, unsigned char* dst, size_t count, DType t,
                bool trailing_allowed) {
  in.clear();
  in.seekg(pos);
  std::streambuf* buf = in.rdbuf();
  const int eof = std::char_traits<char>::eof();
  auto is_space = [](int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; };
  auto skip_space = [&] {
    int c = buf->sgetc();
    while (c != eof && is_space(c)) c = buf->snextc();
    return c;
  };
  std::string token;
  visit_dtype(t, [&](auto tag) {
    using T = decltype(tag);
    for (size_t i = 0; i < count; ++i) {
      int c = skip_space();
      if (c == eof)
        throw InputError(at + ": data size mismatch: the file holds only " + std::to_string(i) + " of the " +
                         values_text(count, t) + " the header gives (truncated)");
      token.clear();
      while (c != eof && !is_space(c)) {
        if (token.size() > 64) throw InputError(at + ": value #" + std::to_string(i + 1) + " is not a number");
        token.push_back(char(c));
        c = buf->snextc();
      }
      store_text_value<T>(at, token, i, t, dst);
    }
  });
  if (!trailing_allowed && skip_space() != eof)
    throw InputError(at + ": data size mismatch: the file holds more than the " + values_text(count, t) +
                     " the header gives (oversized)");
}

}  // namespace

namespace {

// Where a file's values begin, after its line and byte skips, once checked that the rest of the
// file can hold `count` values: exactly (raw), or plausibly (gzip: zlib expands at most ~1032:1;
// ASCII: a digit and a separator per value). Runs for every file before anything is allocated.
long long locate_data(const PayloadSpec& spec, const PayloadFile& file, size_t count, DType t) {
  const std::string at = describe_file(spec.what, file.path);
  long long size = 0;
  std::ifstream in = open_input(spec.what, file.path, size);
  if (file.start > size) throw InputError(at + ": truncated: the data section starts past the end of the file");
  in.seekg(file.start);
  if (!skip_lines(in, spec.line_skip))
    throw InputError(at + ": truncated: the file ends within the " + std::to_string(spec.line_skip) + " lines to skip");
  in.clear();
  long long pos = spec.line_skip > 0 ? static_cast<long long>(in.tellg()) : file.start;
  const long long need = static_cast<long long>(count * dtype_size(t));
  if (spec.byte_skip == -1) {
    if (size - pos < need)
      throw InputError(at + ": data size mismatch: the header needs " + std::to_string(need) + " bytes (" + values_text(count, t) +
                       ") at the end of the file, it holds " + std::to_string(size - pos) + " (truncated)");
    return size - need;
  }
  if (spec.byte_skip > size - pos)
    throw InputError(at + ": truncated: byte skip " + std::to_string(spec.byte_skip) + " passes the end of the file");
  pos += spec.byte_skip;
  const long long have = size - pos;
  if (spec.encoding == Encoding::raw && (have < need || (have > need && !spec.trailing_allowed)))
    throw InputError(at + ": data size mismatch: the header needs " + std::to_string(need) + " bytes (" + values_text(count, t) +
                     ") from offset " + std::to_string(pos) + ", the file holds " + std::to_string(have) +
                     (have < need ? " (truncated)" : " (oversized)"));
  if (spec.encoding == Encoding::gzip && have * 1100 < need)
    throw InputError(at + ": truncated compressed data: " + std::to_string(have) + " bytes cannot hold the " +
                     std::to_string(need) + " the header needs");
  if (spec.encoding == Encoding::ascii && have < 2 * static_cast<long long>(count) - 1)
    throw InputError(at + ": data size mismatch: " + std::to_string(have) + " bytes of text cannot hold the " +
                     values_text(count, t) + " the header gives (truncated)");
  return pos;
}

}  // namespace

namespace {

// A region of a single raw or compressed data file, read without holding the whole grid: raw
// rows by seeking, a compressed stream decoded slice by slice.
void read_region(const PayloadSpec& spec, long long start, const VoxelBox& box, StoredGrid& grid) {
  const size_t esize = dtype_size(grid.dtype);
  const glm::ivec3 n = grid.dims, d = box.dims();
  std::vector<unsigned char> bytes(size_t(d.x) * size_t(d.y) * size_t(d.z) * esize);
  const std::string at = describe_file(spec.what, spec.files[0].path);
  long long size = 0;
  std::ifstream in = open_input(spec.what, spec.files[0].path, size);
  if (spec.encoding == Encoding::raw) {
    const size_t row = size_t(d.x) * esize;
    unsigned char* dst = bytes.data();
    for (int k = box.lo.z; k <= box.hi.z; ++k)
      for (int j = box.lo.y; j <= box.hi.y; ++j, dst += row) {
        const long long voxel = box.lo.x + (long long)n.x * (j + (long long)n.y * k);
        read_raw(at, in, start + voxel * (long long)esize, dst, size_t(d.x), grid.dtype);
      }
  } else {
    RegionSink sink{n, box, esize, bytes.data(), std::vector<unsigned char>(size_t(n.x) * size_t(n.y) * esize)};
    read_gzip(at, in, start, sink, grid.voxel_count(), grid.dtype);
  }
  grid.whole_dims = n;
  grid.region = box;
  grid.dims = d;
  grid.bytes = std::move(bytes);
}

}  // namespace

void read_payload(const PayloadSpec& spec, StoredGrid& grid, const RegionChooser& region) {
  std::optional<VoxelBox> box;
  if (region) {
    box = region(grid.dims, grid.spacing);
    check_region(spec.what, *box, grid.dims);
  }
  const size_t count = grid.voxel_count(), esize = dtype_size(grid.dtype);
  if (spec.files.empty() || count % spec.files.size() != 0)
    throw InputError(spec.what + ": the data files do not split the volume evenly");
  if (spec.byte_skip == -1 && spec.encoding != Encoding::raw)
    throw InputError(spec.what + ": byte skip -1 (data at the end of the file) needs raw encoding");
  if (spec.byte_skip < -1 || spec.line_skip < 0) throw InputError(spec.what + ": negative byte or line skip");
  const size_t per_file = count / spec.files.size();
  std::vector<long long> starts;
  for (const PayloadFile& file : spec.files) starts.push_back(locate_data(spec, file, per_file, grid.dtype));
  if (box && spec.files.size() == 1 && spec.encoding != Encoding::ascii) {
    read_region(spec, starts[0], *box, grid);
    if (spec.big_endian == host_is_little_endian()) swap_bytes(grid.bytes.data(), grid.voxel_count(), esize);
    return;
  }
  grid.bytes.assign(count * esize, 0);
  for (size_t f = 0; f < spec.files.size(); ++f) {
    const std::string at = describe_file(spec.what, spec.files[f].path);
    long long size = 0;
    std::ifstream in = open_input(spec.what, spec.files[f].path, size);
    unsigned char* dst = grid.bytes.data() + f * per_file * esize;
    switch (spec.encoding) {
      case Encoding::raw: read_raw(at, in, starts[f], dst, per_file, grid.dtype); break;
      case Encoding::gzip: {
        WholeSink sink{dst, per_file * esize};
        read_gzip(at, in, starts[f], sink, per_file, grid.dtype);
        break;
      }
      case Encoding::ascii: read_ascii(at, in, starts[f], dst, per_file, grid.dtype, spec.trailing_allowed); break;
    }
  }
  if (spec.encoding != Encoding::ascii && spec.big_endian == host_is_little_endian())
    swap_bytes(grid.bytes.data(), count, esize);
  // Several data files or text: read whole, then cropped (docs/mpi.md).
  if (box) grid = crop(grid, *box);
}

DataFileSpec parse_data_file_spec(const std::string& what, const std::string& value) {
  DataFileSpec spec;
  const auto tokens = split_ws(value);
  if (tokens.empty()) throw InputError(what + ": empty data file name");
  auto parse_subdim = [&](std::string text) {
    if (!text.empty() && (text.back() == 'D' || text.back() == 'd')) text.pop_back();  // MetaImage "LIST 2D"
    const long long d = parse_int(what, "data file subdimension", text);
    if (d < 1 || d > 3) throw InputError(what + ": data file subdimension " + std::to_string(d) + " must be 1, 2 or 3");
    return int(d);
  };
  auto is_integer = [](const std::string& s) {
    char* end = nullptr;
    std::strtoll(s.c_str(), &end, 10);
    return !s.empty() && *end == '\0';
  };
  if (tokens[0] == "LIST" && tokens.size() <= 2) {
    spec.kind = DataFileSpec::Kind::list;
    if (tokens.size() == 2) spec.subdim = parse_subdim(tokens[1]);
  } else if (tokens[0].find('%') != std::string::npos && (tokens.size() == 4 || tokens.size() == 5) &&
             is_integer(tokens[1]) && is_integer(tokens[2]) && is_integer(tokens[3])) {
    spec.kind = DataFileSpec::Kind::pattern;
    spec.name = tokens[0];
    spec.min = parse_int(what, "data file min", tokens[1]);
    spec.max = parse_int(what, "data file max", tokens[2]);
    spec.step = parse_int(what, "data file step", tokens[3]);
    if (tokens.size() == 5) spec.subdim = parse_subdim(tokens[4]);
  } else {
    spec.name = trim(value);  // a single name may contain spaces
  }
  return spec;
}

namespace {

// Expands a pattern with exactly one integer conversion (%d, %i, %Nd, %0Nd; %% is a literal %)
// without handing user text to printf.
std::string format_file_name(const std::string& what, const std::string& pattern, long long number) {
  std::string out;
  int conversions = 0;
  for (size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] != '%') {
      out.push_back(pattern[i]);
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out.push_back('%');
      ++i;
      continue;
    }
    size_t j = i + 1;
    const bool zero = j < pattern.size() && pattern[j] == '0';
    if (zero) ++j;
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100)
      width = width * 10 + (pattern[j++] - '0');
    if (j >= pattern.size() || (pattern[j] != 'd' && pattern[j] != 'i') || width >= 100)
      throw InputError(what + ": data file pattern '" + excerpt(pattern) + "' must hold one %d conversion");
    std::string digits = std::to_string(number < 0 ? -number : number);
    const size_t sign = number < 0 ? 1 : 0;
    if (digits.size() + sign < size_t(width)) digits.insert(0, size_t(width) - digits.size() - sign, zero ? '0' : ' ');
    if (number < 0) digits.insert(zero ? 0 : digits.find_first_not_of(' '), "-");
    out += digits;
    ++conversions;
    i = j;
  }
  if (conversions != 1) throw InputError(what + ": data file pattern '" + excerpt(pattern) + "' must hold exactly one %d conversion");
  return out;
}

}  // namespace

std::vector<PayloadFile> resolve_data_files(const std::string& what, const DataFileSpec& spec,
                                            const std::vector<std::string>& listed, const glm::ivec3& dims) {
  const std::string dir = directory_of(what);
  std::vector<PayloadFile> files;
  if (spec.kind == DataFileSpec::Kind::single) {
    files.push_back({resolve_path(dir, spec.name), 0});
    return files;
  }
  // Each file holds `subdim` leading axes (slices by default); the files cover the others.
  const int subdim = spec.subdim ? spec.subdim : 2;
  long long needed = 1;
  for (int a = subdim; a < 3; ++a) needed *= dims[a];
  if (spec.kind == DataFileSpec::Kind::list) {
    if (static_cast<long long>(listed.size()) != needed)
      throw InputError(what + ": the data file LIST names " + std::to_string(listed.size()) + " files, the sizes need " +
                       std::to_string(needed));
    for (const auto& name : listed) files.push_back({resolve_path(dir, name), 0});
    return files;
  }
  constexpr long long kMaxIndex = 1LL << 40;  // keeps (max - min) / step free of overflow
  if (spec.step == 0) throw InputError(what + ": data file pattern step must not be 0");
  auto out_of_range = [](long long v) { return v < -kMaxIndex || v > kMaxIndex; };
  if (out_of_range(spec.min) || out_of_range(spec.max) || out_of_range(spec.step))
    throw InputError(what + ": data file pattern numbers are out of range");
  const long long span = (spec.max - spec.min) / spec.step;
  const long long count = span < 0 ? 0 : span + 1;
  if (count != needed)
    throw InputError(what + ": data file pattern " + excerpt(spec.name) + " " + std::to_string(spec.min) + " " + std::to_string(spec.max) +
                     " " + std::to_string(spec.step) + " gives " + std::to_string(count) + " files, the sizes need " +
                     std::to_string(needed));
  for (long long k = 0; k < count; ++k)
    files.push_back({resolve_path(dir, format_file_name(what, spec.name, spec.min + k * spec.step)), 0});
  return files;
}

}  // namespace vr::io
