// VTK legacy reader for STRUCTURED_POINTS (https://vtk.org/wp-content/uploads/2015/04/file-formats.pdf):
// ASCII or BINARY (big-endian), DIMENSIONS, SPACING or ASPECT_RATIO, ORIGIN, and the first
// POINT_DATA SCALARS array. Other arrays before it (cell data, vectors, fields...) are skipped
// by their declared sizes; whatever follows it is never read.
#include <cctype>
#include <map>

#include "util/error.h"
#include "volume/formats.h"
#include "volume/header_io.h"
#include "volume/payload.h"

namespace vr::formats {
namespace {

struct VtkType {
  size_t size = 0;              // bytes per value in BINARY files; 0 = unknown type
  std::optional<DType> dtype;  // set for the types a volume can hold
};

VtkType vtk_type(const std::string& text) {
  const std::string t = io::lower(text);
  if (t == "unsigned_char" || t == "vtktypeuint8") return {1, DType::uint8};
  if (t == "char" || t == "signed_char" || t == "vtktypeint8") return {1, DType::int8};
  if (t == "unsigned_short" || t == "vtktypeuint16") return {2, DType::uint16};
  if (t == "short" || t == "vtktypeint16") return {2, DType::int16};
  if (t == "unsigned_int" || t == "vtktypeuint32") return {4, DType::uint32};
  if (t == "int" || t == "vtktypeint32") return {4, DType::int32};
  if (t == "float" || t == "vtktypefloat32") return {4, DType::float32};
  if (t == "double" || t == "vtktypefloat64") return {8, DType::float64};
  if (t == "long" || t == "unsigned_long" || t == "vtktypeint64" || t == "vtktypeuint64" || t == "vtkidtype")
    return {8, std::nullopt};  // skippable, not loadable
  return {};
}

// Values per tuple of the attribute arrays declared "KW NAME TYPE"; 0 for any other keyword.
long long attribute_width(const std::string& kw) {
  static const std::map<std::string, long long> widths = {{"VECTORS", 3},  {"NORMALS", 3},    {"TENSORS", 9},
                                                          {"TENSORS6", 6}, {"GLOBAL_IDS", 1}, {"PEDIGREE_IDS", 1}};
  const auto it = widths.find(kw);
  return it == widths.end() ? 0 : it->second;
}

std::string upper(std::string s) {
  for (auto& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

class VtkParser {
 public:
  VtkParser(const std::string& path, const LoadOptions& options) : path_(path), options_(options), hdr_(path) {}

  StoredGrid parse() {
    read_preamble();
    StoredGrid g;
    g.name = path_;
    g.format = "vtk";
    while (next_tokens()) {
      const std::string kw = upper(tok_[0]);
      if (kw == "POINT_DATA" || kw == "CELL_DATA")
        start_section(kw, g);
      else if (kw == "SCALARS") {
        if (read_scalars(g)) return g;
      } else if (!geometry(kw, g))
        skip_array(kw);
    }
    fail(have_dims_ ? "no POINT_DATA SCALARS array" : "no DIMENSIONS");
    return g;  // not reached
  }

 private:
  [[noreturn]] void fail(const std::string& message) const { throw InputError(path_ + ": " + message); }

  // The version line, the title and ASCII or BINARY.
  void read_preamble() {
    std::string line;
    if (!hdr_.next_line(line) || !io::starts_with(io::lower(line), "# vtk datafile version"))
      throw InputError(path_ + ": not a VTK legacy file (the first line must be '# vtk DataFile Version x.x')");
    if (!hdr_.next_line(line)) fail("the file ends after the first line");  // the title
    // VTK's own reader skips blank lines here (ironProt.vtk has one).
    if (!next_tokens()) fail("the file ends before ASCII or BINARY");
    const std::string mode = upper(io::trim(line_));
    if (mode != "ASCII" && mode != "BINARY") fail("'" + io::excerpt(io::trim(line_)) + "' after the title must be ASCII or BINARY");
    binary_ = mode == "BINARY";
  }

  // DATASET, DIMENSIONS, SPACING (or ASPECT_RATIO), ORIGIN: false for any other keyword.
  bool geometry(const std::string& kw, StoredGrid& g) {
    if (kw == "DATASET") {
      need(2);
      if (upper(tok_[1]) != "STRUCTURED_POINTS")
        fail("dataset '" + io::excerpt(tok_[1]) + "' is not supported (only STRUCTURED_POINTS)");
      dataset_ = true;
    } else if (kw == "DIMENSIONS") {
      const auto d = io::parse_ints3(path_, "DIMENSIONS", rest());
      checked_voxel_count(path_, d[0], d[1], d[2], options_.limits);
      g.dims = glm::ivec3(int(d[0]), int(d[1]), int(d[2]));
      have_dims_ = true;
    } else if (kw == "SPACING" || kw == "ASPECT_RATIO") {
      const auto s = io::parse_reals3(path_, kw, rest());
      g.spacing = glm::dvec3(s[0], s[1], s[2]);
    } else if (kw == "ORIGIN") {
      const auto o = io::parse_reals3(path_, "ORIGIN", rest());
      g.origin = glm::dvec3(o[0], o[1], o[2]);
    } else {
      return false;
    }
    return true;
  }

  // POINT_DATA or CELL_DATA N: the arrays that follow have N tuples.
  void start_section(const std::string& kw, const StoredGrid& g) {
    need(2);
    if (!dataset_) fail(kw + " before DATASET STRUCTURED_POINTS");
    if (!have_dims_) fail(kw + " before DIMENSIONS");
    section_count_ = count_field(kw, tok_[1]);
    point_section_ = kw == "POINT_DATA";
    if (point_section_ && section_count_ != static_cast<long long>(g.voxel_count()))
      fail("POINT_DATA " + tok_[1] + " does not match DIMENSIONS " + std::to_string(g.dims.x) + " " +
           std::to_string(g.dims.y) + " " + std::to_string(g.dims.z) + " (" + std::to_string(g.voxel_count()) +
           " points): header/payload size mismatch");
  }

  // A SCALARS array: the grid's values (true) when it is the first of POINT_DATA, else skipped.
  bool read_scalars(StoredGrid& g) {
    need(3);
    in_section(section_count_, "SCALARS");
    const long long components = tok_.size() > 3 ? io::parse_int(path_, "SCALARS components", tok_[3]) : 1;
    if (components < 1 || components > 4) fail("SCALARS '" + io::excerpt(tok_[1]) + "' has " + tok_[3] + " components (1 to 4 allowed)");
    const VtkType type = known_type(tok_[2]);
    std::string line;
    if (hdr_.peek(12) == "LOOKUP_TABLE") hdr_.next_line(line);
    if (!point_section_) {
      skip_values(section_count_ * components, type.size);
      return false;
    }
    if (components != 1) fail("SCALARS '" + io::excerpt(tok_[1]) + "' has " + tok_[3] + " components: only 1 is supported");
    if (!type.dtype) fail("SCALARS type '" + io::excerpt(tok_[2]) + "' is not supported (64-bit integers)");
    g.dtype = *type.dtype;
    io::PayloadSpec payload;
    payload.what = path_;
    payload.files.push_back({path_, hdr_.offset()});
    payload.encoding = binary_ ? io::Encoding::raw : io::Encoding::ascii;
    payload.big_endian = true;  // VTK legacy BINARY is always big-endian
    payload.trailing_allowed = true;
    io::read_payload(payload, g, options_.region);
    return true;
  }

  // Any other array (or METADATA block) before the scalars, skipped by its declared size; an
  // unknown keyword fails.
  void skip_array(const std::string& kw) {
    if (const long long per = attribute_width(kw)) {
      need(3);
      in_section(section_count_, kw);
      skip_values(section_count_ * per, known_type(tok_[2]).size);
    } else if (kw == "TEXTURE_COORDINATES") {
      need(4);
      in_section(section_count_, kw);
      const long long dim = io::parse_int(path_, kw, tok_[2]);
      if (dim < 1 || dim > 3) fail("TEXTURE_COORDINATES dimension " + tok_[2] + " must be 1, 2 or 3");
      skip_values(section_count_ * dim, known_type(tok_[3]).size);
    } else if (kw == "COLOR_SCALARS") {
      need(3);
      in_section(section_count_, kw);
      const long long n = io::parse_int(path_, kw, tok_[2]);
      if (n < 1 || n > 16) fail("COLOR_SCALARS with " + tok_[2] + " values per point");
      skip_values(section_count_ * n, 1);  // BINARY: unsigned char
    } else if (kw == "LOOKUP_TABLE") {
      need(3);
      skip_values(4 * count_field(kw, tok_[2]), 1);  // BINARY: unsigned char RGBA
    } else if (kw == "FIELD") {
      skip_field();
    } else if (kw == "METADATA") {
      std::string line;
      while (hdr_.next_line(line) && !io::trim(line).empty()) {
      }
    } else {
      fail("unexpected keyword '" + io::excerpt(tok_[0]) + "' on line " + std::to_string(hdr_.line_number()));
    }
  }

  void skip_field() {
    need(3);
    in_section(section_count_, "FIELD");
    const long long arrays = count_field("FIELD arrays", tok_[2]);
    for (long long a = 0; a < arrays; ++a) {
      if (!next_tokens()) fail("the file ends inside FIELD '" + io::excerpt(tok_[1]) + "'");
      need(4);
      const long long components = count_field("FIELD components", tok_[1]);
      const long long tuples = count_field("FIELD tuples", tok_[2]);
      if (components > (1 << 20)) fail("FIELD array '" + io::excerpt(tok_[0]) + "' has " + tok_[1] + " components");
      skip_values(components * tuples, known_type(tok_[3]).size);
    }
  }

  // The next non-empty line, split into tokens; false at the end of the file.
  bool next_tokens() {
    std::string line;
    while (hdr_.next_line(line)) {
      tok_ = io::split_ws(line);
      if (!tok_.empty()) {
        line_ = line;
        return true;
      }
    }
    return false;
  }
  void need(size_t n) const {
    if (tok_.size() < n) fail("line " + std::to_string(hdr_.line_number()) + " '" + io::excerpt(line_) + "' is incomplete");
  }
  std::string rest() const {
    std::string s;
    for (size_t i = 1; i < tok_.size(); ++i) s += tok_[i] + " ";
    return s;
  }
  void in_section(long long count, const std::string& kw) const {
    if (count == 0) fail(kw + " outside POINT_DATA or CELL_DATA");
  }
  // A count of values or arrays; bounded so that products of counts cannot overflow.
  long long count_field(const std::string& field, const std::string& text) const {
    const long long n = io::parse_int(path_, field, text);
    if (n < 1 || n > (1LL << 40)) fail(field + " " + text + " is out of range");
    return n;
  }
  VtkType known_type(const std::string& text) const {
    const VtkType t = vtk_type(text);
    if (t.size == 0) fail("unknown data type '" + io::excerpt(text) + "'");
    return t;
  }
  // Skips `count` values: binary_size bytes each in BINARY files, one token each in ASCII files.
  void skip_values(long long count, size_t binary_size) {
    if (binary_) {
      if (count > hdr_.file_size()) fail("truncated: an array before the scalars runs past the end of the file");
      const long long end = hdr_.offset() + count * static_cast<long long>(binary_size);
      if (end > hdr_.file_size()) fail("truncated: an array before the scalars runs past the end of the file");
      hdr_.seek(end);
    } else if (!hdr_.skip_tokens(count)) {
      fail("truncated: an array before the scalars runs past the end of the file");
    }
  }

  std::string path_;
  const LoadOptions& options_;
  io::HeaderReader hdr_;
  bool binary_ = false, dataset_ = false;
  bool have_dims_ = false, point_section_ = false;
  long long section_count_ = 0;  // tuples of the current POINT_DATA or CELL_DATA section (0: none yet)
  std::vector<std::string> tok_;
  std::string line_;
};

}  // namespace

StoredGrid read_vtk(const std::string& path, const LoadOptions& options) { return VtkParser(path, options).parse(); }

}  // namespace vr::formats
