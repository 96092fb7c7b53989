// MetaImage reader (ITK MetaIO): `.mhd` with a data file, `.mha` with the data after the header
// (ElementDataFile = LOCAL). Element types MET_UCHAR..MET_DOUBLE, spacing, offset, byte order,
// zlib compression, HeaderSize, and file lists or "%d" patterns.
#include <map>

#include "util/error.h"
#include "volume/formats.h"
#include "volume/header_io.h"
#include "volume/payload.h"

namespace vr::formats {
namespace {

std::optional<DType> met_type(const std::string& text) {
  static const std::map<std::string, DType> names = {
      {"MET_CHAR", DType::int8},   {"MET_UCHAR", DType::uint8}, {"MET_SHORT", DType::int16},
      {"MET_USHORT", DType::uint16}, {"MET_INT", DType::int32},  {"MET_UINT", DType::uint32},
      {"MET_FLOAT", DType::float32}, {"MET_DOUBLE", DType::float64}};
  const auto it = names.find(text);
  if (it == names.end()) return std::nullopt;
  return it->second;
}

bool parse_bool(const std::string& what, const std::string& key, const std::string& text) {
  const std::string t = io::lower(text);
  if (t == "true" || t == "1") return true;
  if (t == "false" || t == "0") return false;
  throw InputError(what + ": " + key + " = '" + io::excerpt(text) + "' must be True or False");
}

}  // namespace

StoredGrid read_metaimage(const std::string& path, const LoadOptions& options) {
  io::HeaderReader hdr(path);
  std::map<std::string, std::string> fields;  // keys lowercased: MetaIO writers vary in case
  std::vector<std::string> listed;
  std::string line;
  bool have_data_file = false;
  constexpr long long kMaxHeader = 16 << 20;
  while (hdr.next_line(line)) {
    if (hdr.offset() > kMaxHeader) throw InputError(path + ": header longer than 16 MiB");
    if (have_data_file) {  // only a LIST continues past ElementDataFile
      for (auto& name : io::split_ws(line)) listed.push_back(name);
      continue;
    }
    if (io::trim(line).empty() || io::trim(line)[0] == '#') continue;
    const size_t eq = line.find('=');
    if (eq == std::string::npos) {
      if (fields.empty()) throw InputError(path + ": not a MetaImage header (expected 'Key = Value' lines)");
      throw InputError(path + ": header line " + std::to_string(hdr.line_number()) + ": expected 'Key = Value', got '" + io::excerpt(line) + "'");
    }
    const std::string key = io::lower(io::trim(line.substr(0, eq)));
    const std::string value = io::trim(line.substr(eq + 1));
    if (fields.count(key)) throw InputError(path + ": key '" + io::excerpt(io::trim(line.substr(0, eq))) + "' appears twice");
    fields[key] = value;
    if (key == "elementdatafile") {
      // ElementDataFile ends the header; with LOCAL the data follows right after this line.
      if (io::parse_data_file_spec(path, value).kind != io::DataFileSpec::Kind::list) break;
      have_data_file = true;
    }
  }
  auto field = [&](const std::string& key) -> const std::string* {
    const auto it = fields.find(key);
    return it == fields.end() ? nullptr : &it->second;
  };
  auto required = [&](const std::string& key, const char* shown) -> const std::string& {
    if (const std::string* v = field(key)) return *v;
    throw InputError(path + ": missing required key '" + shown + "'");
  };

  if (const std::string* type = field("objecttype"); type && io::lower(*type) != "image")
    throw InputError(path + ": ObjectType '" + io::excerpt(*type) + "' is not an Image");
  const long long ndims = io::parse_int(path, "NDims", required("ndims", "NDims"));
  if (ndims != 3) throw InputError(path + ": NDims " + std::to_string(ndims) + ": only 3D volumes are supported");
  if (const std::string* channels = field("elementnumberofchannels")) {
    const long long c = io::parse_int(path, "ElementNumberOfChannels", *channels);
    if (c != 1) throw InputError(path + ": ElementNumberOfChannels " + std::to_string(c) + ": only scalar volumes are supported");
  }
  StoredGrid g;
  g.name = path;
  g.format = "metaimage";
  const std::string& type_text = required("elementtype", "ElementType");
  const auto type = met_type(type_text);
  if (!type)
    throw InputError(path + ": unsupported ElementType '" + io::excerpt(type_text) +
                     "' (supported: MET_CHAR, MET_UCHAR, MET_SHORT, MET_USHORT, MET_INT, MET_UINT, MET_FLOAT, MET_DOUBLE)");
  g.dtype = *type;
  const auto dims = io::parse_ints3(path, "DimSize", required("dimsize", "DimSize"));
  checked_voxel_count(path, dims[0], dims[1], dims[2], options.limits);
  g.dims = glm::ivec3(int(dims[0]), int(dims[1]), int(dims[2]));
  // ElementSpacing is the sample distance; ElementSize (the voxel's extent) stands in for it.
  const std::string* spacing = field("elementspacing");
  if (!spacing) spacing = field("elementsize");
  if (spacing) {
    const auto s = io::parse_reals3(path, "ElementSpacing", *spacing);
    g.spacing = glm::dvec3(s[0], s[1], s[2]);
  }
  for (const char* key : {"offset", "origin", "position"})
    if (const std::string* o = field(key)) {
      const auto v = io::parse_reals3(path, "Offset", *o);
      g.origin = glm::dvec3(v[0], v[1], v[2]);
      break;
    }

  io::PayloadSpec payload;
  payload.what = path;
  for (const char* key : {"ElementByteOrderMSB", "BinaryDataByteOrderMSB"})
    if (const std::string* msb = field(io::lower(key))) payload.big_endian = parse_bool(path, key, *msb);
  const bool compressed = field("compresseddata") && parse_bool(path, "CompressedData", *field("compresseddata"));
  const bool binary = !field("binarydata") || parse_bool(path, "BinaryData", *field("binarydata"));
  if (compressed && !binary) throw InputError(path + ": CompressedData = True needs BinaryData = True");
  payload.encoding = compressed ? io::Encoding::gzip : binary ? io::Encoding::raw : io::Encoding::ascii;
  if (const std::string* hs = field("headersize")) {
    payload.byte_skip = io::parse_int(path, "HeaderSize", *hs);
    if (payload.byte_skip < -1) throw InputError(path + ": HeaderSize " + *hs + " must be -1 or more");
  }

  const std::string& data_file = required("elementdatafile", "ElementDataFile");
  if (data_file == "LOCAL") {
    payload.files.push_back({path, hdr.offset()});
  } else {
    payload.files = io::resolve_data_files(path, io::parse_data_file_spec(path, data_file), listed, g.dims);
  }
  io::read_payload(payload, g, options.region);
  return g;
}

}  // namespace vr::formats
