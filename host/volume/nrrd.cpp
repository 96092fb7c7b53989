// NRRD reader (http://teem.sourceforge.net/nrrd/format.html): attached (.nrrd) and detached
// (.nhdr) headers, raw/gzip/ascii encodings, spacings or space directions, space origin, and the
// "data file" forms: one file, LIST, and "%d" patterns with min max step [subdim].
#include <cmath>
#include <map>

#include "util/error.h"
#include "volume/formats.h"
#include "volume/header_io.h"
#include "volume/payload.h"

namespace vr::formats {
namespace {

std::optional<DType> nrrd_type(const std::string& text) {
  static const std::map<std::string, DType> names = {
      {"signed char", DType::int8},      {"int8", DType::int8},          {"int8_t", DType::int8},
      {"uchar", DType::uint8},           {"unsigned char", DType::uint8}, {"uint8", DType::uint8},
      {"uint8_t", DType::uint8},         {"short", DType::int16},        {"short int", DType::int16},
      {"signed short", DType::int16},    {"signed short int", DType::int16}, {"int16", DType::int16},
      {"int16_t", DType::int16},         {"ushort", DType::uint16},      {"unsigned short", DType::uint16},
      {"unsigned short int", DType::uint16}, {"uint16", DType::uint16},  {"uint16_t", DType::uint16},
      {"int", DType::int32},             {"signed int", DType::int32},   {"int32", DType::int32},
      {"int32_t", DType::int32},         {"uint", DType::uint32},        {"unsigned int", DType::uint32},
      {"uint32", DType::uint32},         {"uint32_t", DType::uint32},    {"float", DType::float32},
      {"double", DType::float64}};
  const auto it = names.find(io::lower(text));
  if (it == names.end()) return std::nullopt;
  return it->second;
}

// "(1,0,0) (0,1.5,0) (0,0,2)" -> three vectors; "none" is not allowed for a spatial axis.
std::array<glm::dvec3, 3> parse_vectors(const std::string& what, const std::string& field, const std::string& text,
                                        int count) {
  std::array<glm::dvec3, 3> out{};
  size_t pos = 0;
  for (int a = 0; a < count; ++a) {
    const size_t open = text.find_first_not_of(" \t", pos);
    if (open != std::string::npos && text.compare(open, 4, "none") == 0)
      throw InputError(what + ": " + field + ": axis " + std::to_string(a) + " is 'none' (not a spatial axis)");
    const size_t close = open == std::string::npos ? open : text.find(')', open);
    if (open == std::string::npos || text[open] != '(' || close == std::string::npos)
      throw InputError(what + ": " + field + ": expected " + std::to_string(count) + " vectors like (x,y,z), got '" + io::excerpt(text) + "'");
    std::string inner = text.substr(open + 1, close - open - 1);
    for (char& c : inner)
      if (c == ',') c = ' ';
    const auto v = io::parse_reals3(what, field, inner);
    out[size_t(a)] = glm::dvec3(v[0], v[1], v[2]);
    pos = close + 1;
  }
  if (text.find_first_not_of(" \t", pos) != std::string::npos)
    throw InputError(what + ": " + field + ": more than " + std::to_string(count) + " vectors in '" + io::excerpt(text) + "'");
  return out;
}

// The header's fields (keys lower-case, Teem's alternative spellings folded), the file names of
// "data file: LIST", and whether a blank line ends it (attached data follows).
struct NrrdHeader {
  std::string path;
  std::map<std::string, std::string> fields;
  std::vector<std::string> listed;
  bool blank_line = false;

  const std::string* field(const std::string& key) const {
    const auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
  }
  const std::string& required(const std::string& key) const {
    if (const std::string* v = field(key)) return *v;
    throw InputError(path + ": missing required field '" + key + "'");
  }
};

// A "field: value" line into h.fields; its key, or nullptr for a "key:=value" pair (not a field).
const std::string* add_field(NrrdHeader& h, const std::string& line, int line_number) {
  const size_t kv = line.find(":="), colon = line.find(": ");
  if (kv != std::string::npos && (colon == std::string::npos || kv < colon)) return nullptr;  // key/value pair
  if (colon == std::string::npos)
    throw InputError(h.path + ": header line " + std::to_string(line_number) + ": expected 'field: value', got '" + io::excerpt(line) + "'");
  std::string key = io::lower(io::trim(line.substr(0, colon)));
  // Teem accepts both spellings.
  static const std::map<std::string, std::string> spellings = {
      {"datafile", "data file"}, {"byteskip", "byte skip"}, {"lineskip", "line skip"}, {"axismins", "axis mins"}};
  if (const auto it = spellings.find(key); it != spellings.end()) key = it->second;
  if (h.fields.count(key)) throw InputError(h.path + ": field '" + io::excerpt(key) + "' appears twice");
  const auto added = h.fields.emplace(key, io::trim(line.substr(colon + 2))).first;
  return &added->first;
}

NrrdHeader read_header(const std::string& path, io::HeaderReader& hdr) {
  std::string line;
  if (!hdr.next_line(line) || line.size() != 8 || !io::starts_with(line, "NRRD000") || line[7] < '1' || line[7] > '5')
    throw InputError(path + ": not a NRRD file (the first line must be NRRD0001 to NRRD0005)");
  NrrdHeader h;
  h.path = path;
  bool in_list = false;
  constexpr long long kMaxHeader = 16 << 20;
  while (hdr.next_line(line)) {
    if (hdr.offset() > kMaxHeader) throw InputError(path + ": header longer than 16 MiB (no blank line before the data?)");
    if (line.empty()) {
      h.blank_line = true;
      break;
    }
    if (in_list) {
      h.listed.push_back(io::trim(line));
      continue;
    }
    if (line[0] == '#') continue;
    const std::string* key = add_field(h, line, hdr.line_number());
    if (key && *key == "data file" && io::parse_data_file_spec(path, h.fields[*key]).kind == io::DataFileSpec::Kind::list)
      in_list = true;
  }
  return h;
}

// type, dimension (3) and sizes.
void read_shape(const NrrdHeader& h, const LoadOptions& options, StoredGrid& g) {
  const std::string& path = h.path;
  const std::string& type_text = h.required("type");
  const auto type = nrrd_type(type_text);
  if (!type)
    throw InputError(path + ": unsupported type '" + io::excerpt(type_text) +
                     "' (supported: int8, uint8, int16, uint16, int32, uint32, float, double)");
  g.dtype = *type;
  const long long dimension = io::parse_int(path, "dimension", h.required("dimension"));
  if (dimension != 3) throw InputError(path + ": dimension " + std::to_string(dimension) + ": only 3D volumes are supported");
  const auto sizes = io::parse_ints3(path, "sizes", h.required("sizes"));
  checked_voxel_count(path, sizes[0], sizes[1], sizes[2], options.limits);
  g.dims = glm::ivec3(int(sizes[0]), int(sizes[1]), int(sizes[2]));
}

// encoding and endian (required for multi-byte values unless ASCII).
void read_encoding(const NrrdHeader& h, DType dtype, io::PayloadSpec& payload) {
  const std::string& path = h.path;
  const std::string encoding = io::lower(h.required("encoding"));
  if (encoding == "raw") payload.encoding = io::Encoding::raw;
  else if (encoding == "gzip" || encoding == "gz") payload.encoding = io::Encoding::gzip;
  else if (encoding == "ascii" || encoding == "text" || encoding == "txt") payload.encoding = io::Encoding::ascii;
  else throw InputError(path + ": unsupported encoding '" + io::excerpt(encoding) + "' (supported: raw, gzip, ascii)");
  if (const std::string* endian = h.field("endian")) {
    const std::string e = io::lower(*endian);
    if (e != "little" && e != "big") throw InputError(path + ": endian '" + io::excerpt(*endian) + "' must be little or big");
    payload.big_endian = e == "big";
  } else if (dtype_size(dtype) > 1 && payload.encoding != io::Encoding::ascii) {
    throw InputError(path + ": missing field 'endian' (needed for " + dtype_name(dtype) + " data)");
  }
}

// space dimension, the spacing (space directions or spacings) and the origin (space origin or
// axis mins).
void read_placement(const NrrdHeader& h, StoredGrid& g) {
  const std::string& path = h.path;
  if (const std::string* sd = h.field("space dimension")) {
    const long long n = io::parse_int(path, "space dimension", *sd);
    if (n != 3) throw InputError(path + ": space dimension " + std::to_string(n) + ": only 3 is supported");
  }
  if (const std::string* dirs = h.field("space directions")) {
    // Orientation is not kept: each axis' spacing is the length of its direction vector.
    const auto v = parse_vectors(path, "space directions", *dirs, 3);
    for (int a = 0; a < 3; ++a) g.spacing[a] = glm::length(v[size_t(a)]);
  } else if (const std::string* sp = h.field("spacings")) {
    const auto s = io::parse_reals3(path, "spacings", *sp);
    g.spacing = glm::dvec3(s[0], s[1], s[2]);
  }
  if (const std::string* origin = h.field("space origin")) {
    g.origin = parse_vectors(path, "space origin", *origin, 1)[0];
  } else if (const std::string* mins = h.field("axis mins")) {
    const auto m = io::parse_reals3(path, "axis mins", *mins);
    g.origin = glm::dvec3(m[0], m[1], m[2]);
  }
}

// line skip, byte skip, and the data's files: detached (data file) or after the header.
void read_data_location(const NrrdHeader& h, const io::HeaderReader& hdr, glm::ivec3 dims, io::PayloadSpec& payload) {
  const std::string& path = h.path;
  if (const std::string* skip = h.field("line skip")) payload.line_skip = io::parse_int(path, "line skip", *skip);
  if (const std::string* skip = h.field("byte skip")) payload.byte_skip = io::parse_int(path, "byte skip", *skip);
  if (payload.line_skip < 0) throw InputError(path + ": line skip " + std::to_string(payload.line_skip) + " must not be negative");
  if (payload.byte_skip < -1) throw InputError(path + ": byte skip " + std::to_string(payload.byte_skip) + " must be -1 or more");
  if (const std::string* data_file = h.field("data file")) {
    payload.files = io::resolve_data_files(path, io::parse_data_file_spec(path, *data_file), h.listed, dims);
  } else {
    if (!h.blank_line) throw InputError(path + ": no data: the header names no 'data file' and has no blank line before attached data");
    payload.files.push_back({path, hdr.offset()});
  }
}

}  // namespace

StoredGrid read_nrrd(const std::string& path, const LoadOptions& options) {
  io::HeaderReader hdr(path);
  const NrrdHeader h = read_header(path, hdr);
  StoredGrid g;
  g.name = path;
  g.format = "nrrd";
  read_shape(h, options, g);
  io::PayloadSpec payload;
  payload.what = path;
  read_encoding(h, g.dtype, payload);
  read_placement(h, g);
  read_data_location(h, hdr, g.dims, payload);
  io::read_payload(payload, g, options.region);
  return g;
}

}  // namespace vr::formats
