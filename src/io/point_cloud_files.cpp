#include "point_cloud_files.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "file_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad::io_detail {
namespace {

/// LZF (PCD binary_compressed) expands its input at most this many times: a back reference of
/// 3 bytes gives at most 264 bytes.
constexpr std::uint64_t kMaxLzfRatio = 88;
/// Most fields of a PCD point and most values per field: far above any real cloud, small
/// enough that a point's size cannot overflow.
constexpr std::size_t kMaxFields = 4096;
constexpr std::uint64_t kMaxFieldCount = 1 << 16;

template <typename... Args>
[[noreturn]] void fail(const std::string& path, const Args&... details) {
  failPointCloud(path, details...);
}

std::string readFile(const std::string& path) {
  std::string bytes = readWholeFile(path, "point cloud");
  if (bytes.empty()) fail(path, "the file is empty");
  return bytes;
}

/// The lines of a text header, one at a time; `pos` is where the next one starts.
struct LineReader {
  std::string_view text;
  std::size_t pos = 0;
  std::size_t line = 0;

  bool next(std::string_view& out) {
    if (pos >= text.size()) return false;
    const std::size_t end = text.find('\n', pos);
    const std::size_t stop = end == std::string_view::npos ? text.size() : end;
    out = text.substr(pos, stop - pos);
    if (!out.empty() && out.back() == '\r') out.remove_suffix(1);
    pos = end == std::string_view::npos ? text.size() : end + 1;
    ++line;
    return true;
  }
};

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

std::vector<std::string_view> wordsOf(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i]))
      ++i;
    const std::size_t start = i;
    while (i < line.size() && !isSpace(line[i]))
      ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

/// A decimal integer of at most 18 digits.
std::optional<std::uint64_t> parseUnsigned(std::string_view w) {
  if (w.empty() || w.size() > 18) return std::nullopt;
  std::uint64_t v = 0;
  for (const char c : w) {
    if (c < '0' || c > '9') return std::nullopt;
    v = 10 * v + static_cast<std::uint64_t>(c - '0');
  }
  return v;
}

/// A value of a text body, the whole word (nan and inf included); rounded once to a float for a
/// 4-byte field, as a file's float values are.
std::optional<double> parseValue(std::string_view w, std::size_t size) {
  if (size == 4) {
    const std::optional<float> f = parseNumber<float>(w);
    if (!f) return std::nullopt;
    return *f;
  }
  return parseNumber<double>(w);
}

/// `size` bytes at `p` as an unsigned little- or big-endian integer.
std::uint64_t loadUnsigned(const char* p, std::size_t size, bool big_endian) {
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < size; ++k) {
    const auto byte = static_cast<std::uint64_t>(static_cast<unsigned char>(p[k]));
    v |= byte << (8 * (big_endian ? size - 1 - k : k));
  }
  return v;
}

double loadFloat(const char* p, std::size_t size, bool big_endian) {
  const std::uint64_t bits = loadUnsigned(p, size, big_endian);
  if (size == 4) {
    float f = 0.0f;
    const auto b32 = static_cast<std::uint32_t>(bits);
    std::memcpy(&f, &b32, sizeof f);
    return f;
  }
  double d = 0.0;
  std::memcpy(&d, &bits, sizeof d);
  return d;
}

/// LZF decompression of `in` into exactly `out_size` bytes; nullopt for corrupt data. The output
/// grows as it is produced, so corrupt data is found before much memory is committed.
std::optional<std::vector<char>> lzfDecompress(std::string_view in, std::size_t out_size) {
  std::vector<char> out;
  out.reserve(std::min<std::size_t>(out_size, std::size_t{1} << 24));
  std::size_t ip = 0;
  const auto byte = [&in](std::size_t i) { return static_cast<unsigned char>(in[i]); };
  while (ip < in.size()) {
    const std::size_t op = out.size();
    const unsigned ctrl = byte(ip++);
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      const std::size_t len = ctrl + 1;
      if (in.size() - ip < len || out_size - op < len) return std::nullopt;
      out.insert(out.end(), in.data() + ip, in.data() + ip + len);
      ip += len;
      continue;
    }
    std::size_t len = ctrl >> 5;  // a back reference
    std::size_t back = static_cast<std::size_t>(ctrl & 0x1f) << 8;
    if (len == 7) {
      if (ip >= in.size()) return std::nullopt;
      len += byte(ip++);
    }
    if (ip >= in.size()) return std::nullopt;
    back += byte(ip++) + 1;
    len += 2;
    if (back > op || out_size - op < len) return std::nullopt;
    for (std::size_t k = 0; k < len; ++k) {
      const char c = out[out.size() - back];
      out.push_back(c);
    }
  }
  if (out.size() != out_size) return std::nullopt;
  return out;
}

// ---- PCD ----

struct PcdField {
  std::string name;
  std::uint64_t size = 0;
  char type = 0;
  std::uint64_t count = 1;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t points = 0;
  std::string data;           // ascii | binary | binary_compressed
  std::size_t data_pos = 0;   // first byte after the DATA line
  std::size_t data_line = 0;  // its line number
};

template <typename Parse>
void parseList(const std::string& path, std::size_t line, const std::vector<std::string_view>& w,
               Parse parse) {
  for (std::size_t i = 1; i < w.size(); ++i) {
    if (!parse(i - 1, w[i])) {
      fail(path, "line ", line, ": ", w[0], " entry '", excerpt(w[i]), "' is not valid");
    }
  }
}

PcdHeader readPcdHeader(const std::string& path, std::string_view bytes) {
  LineReader lines{bytes};
  PcdHeader h;
  std::vector<std::string> names;
  std::vector<std::uint64_t> sizes, counts;
  std::vector<char> types;
  std::optional<std::uint64_t> width, height, points;
  std::string_view line;
  while (h.data.empty() && lines.next(line)) {
    const std::vector<std::string_view> w = wordsOf(line);
    if (w.empty() || w[0].front() == '#') continue;
    const std::string key(w[0]);
    const std::size_t at = lines.line;
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS" || key == "COLUMNS") {
      if (w.size() - 1 > kMaxFields) fail(path, "line ", at, ": more than ", kMaxFields, " fields");
      names.assign(w.begin() + 1, w.end());
    } else if (key == "SIZE") {
      parseList(path, at, w, [&](std::size_t, std::string_view s) {
        const auto v = parseUnsigned(s);
        if (!v || (*v != 1 && *v != 2 && *v != 4 && *v != 8)) return false;
        sizes.push_back(*v);
        return true;
      });
    } else if (key == "TYPE") {
      parseList(path, at, w, [&](std::size_t, std::string_view s) {
        if (s.size() != 1 || (s[0] != 'I' && s[0] != 'U' && s[0] != 'F')) return false;
        types.push_back(s[0]);
        return true;
      });
    } else if (key == "COUNT") {
      parseList(path, at, w, [&](std::size_t, std::string_view s) {
        const auto v = parseUnsigned(s);
        if (!v || *v > kMaxFieldCount) return false;
        counts.push_back(*v);
        return true;
      });
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      const auto v = w.size() == 2 ? parseUnsigned(w[1]) : std::nullopt;
      if (!v || *v > 0xffffffffULL) {
        fail(path, "line ", at, ": ", key, " needs one count of at most 2^32 - 1");
      }
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = *v;
    } else if (key == "DATA") {
      h.data = w.size() == 2 ? lower(w[1]) : "";
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed") {
        fail(path, "line ", at, ": DATA must be ascii, binary or binary_compressed");
      }
      h.data_pos = lines.pos;
      h.data_line = at;
    } else {
      fail(path, "line ", at, ": unknown PCD header entry '", excerpt(key), "'");
    }
  }
  if (names.empty()) fail(path, "the PCD header has no FIELDS (not a PCD file?)");
  if (h.data.empty()) fail(path, "the PCD header has no DATA line");
  if (sizes.size() != names.size() || types.size() != names.size()) {
    fail(path, "the PCD header has ", names.size(), " FIELDS but ", sizes.size(), " SIZE and ",
         types.size(), " TYPE entries");
  }
  if (counts.empty()) counts.assign(names.size(), 1);
  if (counts.size() != names.size()) {
    fail(path, "the PCD header has ", names.size(), " FIELDS but ", counts.size(),
         " COUNT entries");
  }
  // Versions 0.5 and 0.6 have POINTS without WIDTH and HEIGHT.
  if (!width && !points) fail(path, "the PCD header has no WIDTH");
  if (!width) width = points;
  h.points = *width * height.value_or(1);
  if (points && *points != h.points) {
    fail(path, "the PCD header's POINTS ", *points, " is not WIDTH x HEIGHT = ", h.points);
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    h.fields.push_back({names[i], sizes[i], types[i], counts[i]});
  return h;
}

/// Index of coordinate field `name`. @throws InputError if it is missing or not a float.
std::size_t coordinateField(const std::string& path, const std::vector<PcdField>& fields,
                            const char* name) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const PcdField& f = fields[i];
    if (f.name != name) continue;
    if (f.type != 'F' || (f.size != 4 && f.size != 8) || f.count != 1) {
      fail(path, "field '", name, "' is TYPE ", f.type, " SIZE ", f.size, " COUNT ", f.count,
           " (x, y and z must be float32 or float64, COUNT 1)");
    }
    return i;
  }
  fail(path, "no field '", name, "' (the cloud needs x, y and z fields)");
}

[[noreturn]] void tooManyPoints(const std::string& path, std::uint64_t points,
                                std::size_t file_bytes) {
  fail(path, "the PCD header declares ", points, " points, more than the ", file_bytes,
       " bytes of the file can hold");
}

std::vector<Vec3> pcdAscii(const std::string& path, std::string_view bytes, const PcdHeader& h,
                           const std::size_t (&xyz)[3]) {
  std::uint64_t tokens = 0;
  std::size_t token_of[3] = {0, 0, 0};
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    for (int a = 0; a < 3; ++a) {
      if (xyz[a] == f) token_of[a] = tokens;
    }
    tokens += h.fields[f].count;
  }
  // A value takes a character and a separator.
  if (h.points > (bytes.size() - h.data_pos + 1) / (2 * tokens)) {
    tooManyPoints(path, h.points, bytes.size());
  }
  std::vector<Vec3> out;
  out.reserve(h.points);
  LineReader lines{bytes, h.data_pos, h.data_line};
  std::string_view line;
  while (out.size() < h.points) {
    if (!lines.next(line)) {
      fail(path, "the data ends after ", out.size(), " of ", h.points, " points");
    }
    const std::vector<std::string_view> w = wordsOf(line);
    if (w.empty()) continue;
    if (w.size() < tokens) {
      fail(path, "line ", lines.line, ": ", w.size(), " values, expected ", tokens);
    }
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      const auto v = parseValue(w[token_of[a]], h.fields[xyz[a]].size);
      if (!v) fail(path, "line ", lines.line, ": '", excerpt(w[token_of[a]]), "' is not a number");
      p[a] = *v;
    }
    out.push_back(p);
  }
  return out;
}

std::vector<Vec3> readPcd(const std::string& path, std::string_view bytes) {
  const PcdHeader h = readPcdHeader(path, bytes);
  const std::size_t xyz[3] = {coordinateField(path, h.fields, "x"),
                              coordinateField(path, h.fields, "y"),
                              coordinateField(path, h.fields, "z")};
  if (h.points == 0) fail(path, "no point left (the PCD header declares 0 points)");
  if (h.data == "ascii") return pcdAscii(path, bytes, h, xyz);

  // Binary layouts: a point's fields one after the other (binary), or each field's values for
  // all points one after the other (binary_compressed, after decompression). Padding fields "_"
  // take their bytes in both, as PCL 1.13 reads them.
  const bool by_field = h.data == "binary_compressed";
  std::uint64_t point_bytes = 0;
  std::vector<std::uint64_t> offset(h.fields.size());
  for (std::size_t f = 0; f < h.fields.size(); ++f) {
    offset[f] = point_bytes;
    point_bytes += h.fields[f].size * h.fields[f].count;
  }
  std::string_view data = bytes.substr(h.data_pos);
  std::vector<char> unpacked;
  if (by_field) {
    if (data.size() < 8) fail(path, "the compressed data has no size header");
    const std::uint64_t packed = loadUnsigned(data.data(), 4, false);
    const std::uint64_t size = loadUnsigned(data.data() + 4, 4, false);
    data.remove_prefix(8);
    if (h.points > size / point_bytes || size != h.points * point_bytes) {
      fail(path, "the compressed data unpacks to ", size, " bytes, not the ", h.points, " x ",
           point_bytes, " bytes of the declared points");
    }
    if (packed > data.size()) {
      fail(path, "the compressed data declares ", packed, " bytes; the file has ", data.size());
    }
    if (size > kMaxLzfRatio * packed) {
      fail(path, "the compressed data declares ", size, " bytes from ", packed,
           " (LZF expands at most ", kMaxLzfRatio, " times)");
    }
    auto out = lzfDecompress(data.substr(0, packed), size);
    if (!out) fail(path, "the compressed data is corrupt (LZF)");
    unpacked = std::move(*out);
    data = std::string_view(unpacked.data(), unpacked.size());
  } else if (h.points > data.size() / point_bytes) {
    tooManyPoints(path, h.points, bytes.size());
  }
  std::vector<Vec3> out(h.points);
  for (int a = 0; a < 3; ++a) {
    const PcdField& f = h.fields[xyz[a]];
    const std::uint64_t start = by_field ? offset[xyz[a]] * h.points : offset[xyz[a]];
    const std::uint64_t stride = by_field ? f.size : point_bytes;
    for (std::uint64_t i = 0; i < h.points; ++i)
      out[i][a] = loadFloat(data.data() + start + i * stride, f.size, false);
  }
  return out;
}

// ---- PLY ----

struct PlyProperty {
  std::string name;
  std::size_t size = 0;  // bytes of a value (of an item, for a list)
  bool is_float = false;
  bool is_signed = false;
  bool list = false;
  std::size_t count_size = 0;  // bytes of a list's count
  bool count_signed = false;   // whether that count's type is signed
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

/// Bytes of a PLY scalar type, and whether it is a float / signed; false for an unknown name.
bool plyType(std::string_view name, std::size_t& size, bool& is_float, bool& is_signed) {
  struct Type {
    const char* a;
    const char* b;
    std::size_t size;
    bool is_float;
    bool is_signed;
  };
  static const Type kTypes[] = {
      {"char", "int8", 1, false, true},    {"uchar", "uint8", 1, false, false},
      {"short", "int16", 2, false, true},  {"ushort", "uint16", 2, false, false},
      {"int", "int32", 4, false, true},    {"uint", "uint32", 4, false, false},
      {"float", "float32", 4, true, true}, {"double", "float64", 8, true, true},
  };
  for (const Type& t : kTypes) {
    if (name == t.a || name == t.b) {
      size = t.size;
      is_float = t.is_float;
      is_signed = t.is_signed;
      return true;
    }
  }
  return false;
}

/// Reads values of a PLY body: tokens (ascii) or bytes (binary).
class PlyBody {
 public:
  PlyBody(const std::string& path, std::string_view data, bool ascii, bool big_endian)
      : path_(path), data_(data), ascii_(ascii), big_endian_(big_endian) {}

  std::size_t left() const { return data_.size() - pos_; }

  double value(std::size_t size, bool is_float, bool is_signed) {
    if (ascii_) {
      const std::string_view w = token();
      const auto v = parseValue(w, is_float ? size : 8);
      if (!v) fail(path_, "'", excerpt(w), "' is not a number");
      return *v;
    }
    if (left() < size) fail(path_, "the data ends early");
    const char* p = data_.data() + pos_;
    pos_ += size;
    if (is_float) return loadFloat(p, size, big_endian_);
    const std::uint64_t u = loadUnsigned(p, size, big_endian_);
    if (!is_signed) return static_cast<double>(u);
    const std::uint64_t sign = std::uint64_t{1} << (8 * size - 1);
    return static_cast<double>(static_cast<std::int64_t>(u ^ sign) -
                               static_cast<std::int64_t>(sign));
  }

  /// Skips one value of property `p` (a list: its count and its items).
  void skip(const PlyProperty& p) {
    if (!p.list) {
      (void)value(p.size, p.is_float, p.is_signed);
      return;
    }
    const double n = value(p.count_size, false, p.count_signed);
    if (!(n >= 0.0 && n <= static_cast<double>(left()) && n == std::floor(n))) {
      fail(path_, "a list of ", n, " items does not fit in the file");
    }
    for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(n); ++k)
      (void)value(p.size, p.is_float, p.is_signed);
  }

 private:
  std::string_view token() {
    while (pos_ < data_.size() && isSpace(data_[pos_]))
      ++pos_;
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !isSpace(data_[pos_]))
      ++pos_;
    if (pos_ == start) fail(path_, "the data ends early");
    return data_.substr(start, pos_ - start);
  }

  const std::string& path_;
  std::string_view data_;
  std::size_t pos_ = 0;
  bool ascii_;
  bool big_endian_;
};

std::vector<Vec3> readPly(const std::string& path, std::string_view bytes) {
  LineReader lines{bytes};
  std::string_view line;
  if (!lines.next(line) || line != "ply")
    fail(path, "not a PLY file (the first line is not 'ply')");
  std::string format;
  std::vector<PlyElement> elements;
  bool ended = false;
  while (!ended && lines.next(line)) {
    const std::vector<std::string_view> w = wordsOf(line);
    const std::size_t at = lines.line;
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "format") {
      format = w.size() >= 2 ? std::string(w[1]) : "";
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian") {
        fail(path, "line ", at,
             ": the format must be ascii, binary_little_endian or binary_big_endian");
      }
    } else if (w[0] == "element") {
      const auto n = w.size() == 3 ? parseUnsigned(w[2]) : std::nullopt;
      if (!n) fail(path, "line ", at, ": expected 'element NAME COUNT'");
      elements.push_back({std::string(w[1]), *n, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) fail(path, "line ", at, ": a property before any element");
      PlyProperty p;
      bool ok = false;
      if (w.size() == 3) {
        ok = plyType(w[1], p.size, p.is_float, p.is_signed);
        p.name = std::string(w[2]);
      } else if (w.size() == 5 && w[1] == "list") {
        bool count_float = false;
        ok = plyType(w[2], p.count_size, count_float, p.count_signed) && !count_float &&
             plyType(w[3], p.size, p.is_float, p.is_signed);
        p.list = true;
        p.name = std::string(w[4]);
      }
      if (!ok) fail(path, "line ", at, ": a property needs a known type (", excerpt(line), ")");
      elements.back().properties.push_back(p);
    } else if (w[0] == "end_header") {
      ended = true;
    } else {
      fail(path, "line ", at, ": unknown PLY header entry '", excerpt(w[0]), "'");
    }
  }
  if (!ended) fail(path, "the PLY header has no end_header");
  if (format.empty()) fail(path, "the PLY header has no format line");
  const auto vertex = std::find_if(elements.begin(), elements.end(),
                                   [](const PlyElement& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) fail(path, "no vertex element");
  std::size_t xyz[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    const char* name = a == 0 ? "x" : a == 1 ? "y" : "z";
    const auto& props = vertex->properties;
    const auto it = std::find_if(props.begin(), props.end(),
                                 [name](const PlyProperty& p) { return p.name == name; });
    if (it == props.end()) fail(path, "no vertex property '", name, "'");
    if (it->list || !it->is_float) {
      fail(path, "vertex property '", name, "' must be a float or a double");
    }
    xyz[a] = static_cast<std::size_t>(it - props.begin());
  }
  if (vertex->count == 0) fail(path, "no point left (the PLY header declares 0 vertices)");

  PlyBody body(path, bytes.substr(lines.pos), format == "ascii", format == "binary_big_endian");
  for (auto e = elements.begin(); e != vertex; ++e) {
    if (e->properties.empty()) continue;
    if (e->count > body.left()) fail(path, "element '", e->name, "' does not fit in the file");
    for (std::uint64_t i = 0; i < e->count; ++i)
      for (const PlyProperty& p : e->properties)
        body.skip(p);
  }
  // The fewest bytes a vertex can take: its scalars and list counts (two characters a value in
  // ascii).
  std::uint64_t min_bytes = 0;
  for (const PlyProperty& p : vertex->properties)
    min_bytes += format == "ascii" ? 2 : p.list ? p.count_size : p.size;
  if (vertex->count > (body.left() + 1) / min_bytes) {
    fail(path, "the PLY header declares ", vertex->count, " vertices, more than the ", bytes.size(),
         " bytes of the file can hold");
  }
  std::vector<Vec3> out(vertex->count);
  for (Vec3& v : out) {
    for (std::size_t k = 0; k < vertex->properties.size(); ++k) {
      const PlyProperty& p = vertex->properties[k];
      const int a = k == xyz[0] ? 0 : k == xyz[1] ? 1 : k == xyz[2] ? 2 : -1;
      if (a < 0) {
        body.skip(p);
      } else {
        v[a] = body.value(p.size, p.is_float, p.is_signed);
      }
    }
  }
  return out;
}

}  // namespace

std::vector<Vec3> readPcdPoints(const std::string& path) {
  const std::string bytes = readFile(path);
  return readPcd(path, bytes);
}

std::vector<Vec3> readPlyPoints(const std::string& path) {
  const std::string bytes = readFile(path);
  return readPly(path, bytes);
}

}  // namespace voxroad::io_detail
