#include "voxroad/io/nrrd.hpp"

#include <zlib.h>
#include <cerrno>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <locale>
#include <optional>
#include <string_view>
#include <vector>

#include "file_util.hpp"
#include "internal/atomic_file.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using io_detail::excerpt;
using io_detail::lower;
using io_detail::trim;

constexpr std::size_t kChunkBytes = std::size_t{1} << 18;

/// Throws InputError "NRRD '<path>': field '<field>': <details>".
template <typename... Args>
[[noreturn]] void fail(const std::string& path, std::string_view field, const Args&... details) {
  throwInputError("NRRD '", path, "': field '", field, "': ", details...);
}

std::optional<double> parseDouble(std::string_view s) {
  return io_detail::parseNumber<double>(trim(s));
}

/// Whitespace-separated tokens.
std::vector<std::string_view> tokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) {
      ++i;
    }
    const std::size_t begin = i;
    while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) {
      ++i;
    }
    if (i > begin) out.push_back(s.substr(begin, i - begin));
  }
  return out;
}

/// Parses an NRRD vector "(a,b,c)" with three finite components.
std::optional<Vec3> parseVector(std::string_view s) {
  s = trim(s);
  if (s.size() < 2 || s.front() != '(' || s.back() != ')') return std::nullopt;
  s = s.substr(1, s.size() - 2);
  Vec3 v;
  for (int a = 0; a < 3; ++a) {
    const std::size_t comma = s.find(',');
    if ((a < 2) != (comma != std::string_view::npos)) return std::nullopt;
    const std::optional<double> c = parseDouble(s.substr(0, comma));
    if (!c || !std::isfinite(*c)) return std::nullopt;
    v[a] = *c;
    if (comma != std::string_view::npos) s.remove_prefix(comma + 1);
  }
  return v;
}

/// The vectors of a "space directions" value: "(..) (..) (..)"; spaces inside are allowed.
std::vector<std::string_view> vectorTokens(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) {
      ++i;
    }
    if (i == s.size()) break;
    const std::size_t begin = i;
    if (s[i] == '(') {
      const std::size_t close = s.find(')', i);
      i = close == std::string_view::npos ? s.size() : close + 1;
    } else {
      while (i < s.size() && !std::isspace(static_cast<unsigned char>(s[i]))) {
        ++i;
      }
    }
    out.push_back(s.substr(begin, i - begin));
  }
  return out;
}

/// Checks three per-axis voxel sizes are positive, finite and equal; returns the common size.
double commonSpacing(const std::string& path, std::string_view field, const double (&d)[3]) {
  for (int a = 0; a < 3; ++a) {
    if (!std::isfinite(d[a]) || d[a] <= 0.0) {
      fail(path, field, "voxel size of axis ", a, " must be positive and finite, got ", d[a]);
    }
  }
  for (int a = 1; a < 3; ++a) {
    if (std::abs(d[a] - d[0]) > 1e-9 * d[0]) {
      fail(path, field, "voxel sizes differ (", d[0], ", ", d[1], ", ", d[2],
           "); voxroad needs cubic voxels (one common spacing)");
    }
  }
  return d[0];
}

/// Header fields voxroad uses, as parsed.
struct Header {
  std::optional<int> dimension;
  std::optional<std::array<long long, 3>> sizes;
  bool type_seen = false;
  std::optional<double> direction_spacing;  // from "space directions"
  std::optional<double> spacings;           // from "spacings"
  std::optional<Vec3> origin;
  std::optional<bool> gzip;
};

void parseField(const std::string& path, const std::string& key, std::string_view value,
                Header& h) {
  if (key == "type") {
    const std::string t = lower(value);
    if (t != "uint8" && t != "uchar" && t != "unsigned char" && t != "uint8_t") {
      fail(path, "type", "unsupported type '", excerpt(value),
           "'; voxroad reads uint8 (uchar, unsigned char) occupancy maps only");
    }
    h.type_seen = true;
  } else if (key == "dimension") {
    const std::optional<double> d = parseDouble(value);
    if (!d || *d != 3.0) {
      fail(path, "dimension", "must be 3 for an occupancy map, got '", excerpt(value), "'");
    }
    h.dimension = 3;
  } else if (key == "sizes") {
    const std::vector<std::string_view> t = tokens(value);
    if (t.size() != 3) {
      fail(path, "sizes", "expected 3 sizes, got ", t.size(), " ('", excerpt(value), "')");
    }
    std::array<long long, 3> s{};
    for (int a = 0; a < 3; ++a) {
      const auto [end, ec] = std::from_chars(t[a].data(), t[a].data() + t[a].size(), s[a]);
      if (ec != std::errc() || end != t[a].data() + t[a].size() || s[a] <= 0) {
        fail(path, "sizes", "size ", a, " must be a positive integer, got '", excerpt(t[a]), "'");
      }
    }
    const double total = static_cast<double>(s[0]) * s[1] * s[2];
    if (total > static_cast<double>(std::numeric_limits<std::int32_t>::max())) {
      fail(path, "sizes", s[0], " x ", s[1], " x ", s[2],
           " voxels exceed the supported maximum of 2^31 - 1");
    }
    h.sizes = s;
  } else if (key == "space dimension") {
    const std::optional<double> d = parseDouble(value);
    if (!d || *d != 3.0) fail(path, "space dimension", "must be 3, got '", excerpt(value), "'");
  } else if (key == "space directions") {
    const std::vector<std::string_view> t = vectorTokens(value);
    if (t.size() != 3) {
      fail(path, "space directions", "expected 3 vectors, got ", t.size(), " ('", excerpt(value),
           "')");
    }
    double spacing[3];
    for (int a = 0; a < 3; ++a) {
      const std::optional<Vec3> v = parseVector(t[a]);
      if (!v) {
        fail(path, "space directions", "axis ", a, ": '", excerpt(t[a]),
             "' is not a vector (x,y,z) of finite numbers");
      }
      spacing[a] = (*v)[a];
      for (int b = 0; b < 3; ++b) {
        if (b != a && std::abs((*v)[b]) > 1e-9 * std::abs(spacing[a])) {
          fail(path, "space directions", "axis ", a, " direction ", excerpt(t[a]),
               " is not axis-aligned; voxroad needs (r,0,0) (0,r,0) (0,0,r)");
        }
      }
    }
    h.direction_spacing = commonSpacing(path, "space directions", spacing);
  } else if (key == "spacings") {
    const std::vector<std::string_view> t = tokens(value);
    if (t.size() != 3) {
      fail(path, "spacings", "expected 3 spacings, got ", t.size(), " ('", excerpt(value), "')");
    }
    double spacing[3];
    for (int a = 0; a < 3; ++a) {
      const std::optional<double> d = parseDouble(t[a]);
      if (!d) fail(path, "spacings", "axis ", a, ": '", excerpt(t[a]), "' is not a number");
      spacing[a] = *d;
    }
    h.spacings = commonSpacing(path, "spacings", spacing);
  } else if (key == "space origin") {
    const std::optional<Vec3> v = parseVector(value);
    if (!v) fail(path, "space origin", "'", excerpt(value), "' is not a vector (x,y,z)");
    h.origin = *v;
  } else if (key == "encoding") {
    const std::string e = lower(value);
    if (e == "raw") {
      h.gzip = false;
    } else if (e == "gzip" || e == "gz") {
      h.gzip = true;
    } else {
      fail(path, "encoding", "unsupported encoding '", excerpt(value),
           "'; voxroad reads raw and gzip only");
    }
  } else if (key == "data file" || key == "datafile") {
    fail(path, key, "detached data files are not supported; store the data in the .nrrd file");
  } else if (key == "line skip" || key == "lineskip" || key == "byte skip" || key == "byteskip") {
    const std::optional<double> d = parseDouble(value);
    if (!d || *d != 0.0) fail(path, key, "only 0 is supported, got '", excerpt(value), "'");
  }
  // Every other field (endian, space, kinds, units, content, ...) does not affect a uint8
  // occupancy map and is ignored.
}

bool isMagic(std::string_view line) {
  return line.size() == 8 && line.substr(0, 7) == "NRRD000" && line[7] >= '1' && line[7] <= '5';
}

/// Reads the header lines up to and including the blank line that ends it.
Header readHeader(std::istream& in, const std::string& path) {
  std::string line;
  if (!std::getline(in, line) || !isMagic(trim(line))) {
    fail(path, "magic", "expected 'NRRD0001' .. 'NRRD0005' on the first line, got '",
         excerpt(trim(line)), "'");
  }
  Header h;
  for (int line_no = 2;; ++line_no) {
    if (!std::getline(in, line)) {
      fail(path, "header", "end of file before the blank line that ends the header");
    }
    const std::string_view l = trim(line);
    if (l.empty()) break;
    const bool binary = std::any_of(l.begin(), l.end(), [](char c) {
      return std::iscntrl(static_cast<unsigned char>(c)) && c != '\t';
    });
    if (binary) {
      fail(path, "header", "line ", line_no,
           " is not text; is the blank line between header and data missing?");
    }
    if (l.front() == '#') continue;
    const std::size_t colon = l.find(':');
    if (colon == std::string_view::npos) {
      fail(path, "header", "line ", line_no, " '", excerpt(l),
           "' is neither a 'field: value' line nor a comment");
    }
    if (colon + 1 < l.size() && l[colon + 1] == '=') continue;  // key:=value pairs carry no data
    parseField(path, lower(trim(l.substr(0, colon))), trim(l.substr(colon + 1)), h);
  }
  return h;
}

void readRaw(std::istream& in, const std::string& path, std::vector<std::uint8_t>& cells) {
  const std::size_t expected = cells.size();
  in.read(reinterpret_cast<char*>(cells.data()), static_cast<std::streamsize>(expected));
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got < expected) {
    fail(path, "data", "truncated raw data: expected ", expected, " bytes after the header, got ",
         got);
  }
  in.ignore(std::numeric_limits<std::streamsize>::max());
  const auto extra = static_cast<std::size_t>(in.gcount());
  if (extra > 0) {
    fail(path, "data", "extra data: expected ", expected, " bytes after the header, got ",
         expected + extra);
  }
}

/// Before the grid is allocated: the data after the header must be able to hold `voxels` bytes
/// (raw: at least that many bytes; gzip: deflate expands at most 1032 times, plus its headers).
/// Streams that cannot seek (pipes) are checked while reading instead.
void checkDataLength(std::istream& in, const std::string& path, std::uint64_t voxels, bool gzip) {
  const std::streampos start = in.tellg();
  if (start < 0 || !in.seekg(0, std::ios::end)) {
    in.clear();
    return;
  }
  const std::streampos end = in.tellg();
  in.seekg(start);
  if (end < start) return;
  const auto bytes = static_cast<std::uint64_t>(end - start);
  using io_detail::kMaxDeflateRatio;
  constexpr std::uint64_t kGzipOverhead = 64;
  if (!gzip && bytes < voxels) {
    fail(path, "data", "truncated raw data: expected ", voxels, " bytes after the header, got ",
         bytes);
  }
  if (gzip && bytes * kMaxDeflateRatio + kGzipOverhead < voxels) {
    fail(path, "data", "truncated gzip data: 'sizes' declares ", voxels, " voxels, more than the ",
         bytes, " bytes of gzip data can hold (deflate expands at most ", kMaxDeflateRatio,
         " times)");
  }
}

/// Ends a zlib inflate stream when it goes out of scope.
struct InflateGuard {
  z_stream* stream;
  ~InflateGuard() { inflateEnd(stream); }
};

void readGzip(std::istream& in, const std::string& path, std::vector<std::uint8_t>& cells) {
  const std::size_t expected = cells.size();
  z_stream zs{};
  // 15 + 32: accept the gzip wrapper NRRD writers use, and a zlib wrapper as well.
  if (inflateInit2(&zs, 15 + 32) != Z_OK) fail(path, "data", "cannot initialise zlib");
  const InflateGuard guard{&zs};

  std::vector<unsigned char> input(kChunkBytes);
  unsigned char overflow[4096];  // decompressed bytes beyond the expected size go here
  std::size_t produced = 0;
  bool stream_ended = false;
  const auto refill = [&]() {
    // Keep unread input at the front of the buffer and append from the file.
    std::copy(zs.next_in, zs.next_in + zs.avail_in, input.data());
    in.read(reinterpret_cast<char*>(input.data()) + zs.avail_in,
            static_cast<std::streamsize>(input.size() - zs.avail_in));
    zs.next_in = input.data();
    zs.avail_in += static_cast<uInt>(in.gcount());
  };
  zs.next_in = input.data();
  zs.avail_in = 0;
  bool file_done = false;
  for (;;) {
    if (zs.avail_in == 0 && !file_done) {
      refill();
      file_done = zs.avail_in == 0;
    }
    const bool into_cells = produced < expected;
    if (into_cells) {
      zs.next_out = cells.data() + produced;
      zs.avail_out = static_cast<uInt>(expected - produced);
    } else {
      zs.next_out = overflow;
      zs.avail_out = sizeof(overflow);
    }
    const uInt room = zs.avail_out;
    const int ret = inflate(&zs, Z_NO_FLUSH);
    produced += room - zs.avail_out;
    if (ret == Z_STREAM_END) {
      if (zs.avail_in < 2) refill();
      if (zs.avail_in == 0) {
        stream_ended = true;
        break;
      }
      // A gzip file may hold several members back to back; anything else is trailing junk.
      if (zs.avail_in >= 2 && zs.next_in[0] == 0x1f && zs.next_in[1] == 0x8b) {
        if (inflateReset(&zs) != Z_OK) fail(path, "data", "cannot reset zlib");
        continue;
      }
      std::size_t junk = zs.avail_in;
      in.ignore(std::numeric_limits<std::streamsize>::max());
      junk += static_cast<std::size_t>(in.gcount());
      fail(path, "data", "extra data: ", junk, " bytes follow the end of the gzip stream");
    }
    if (ret == Z_DATA_ERROR || ret == Z_NEED_DICT || ret == Z_STREAM_ERROR) {
      fail(path, "data", "corrupt gzip data after ", produced,
           " decompressed bytes (zlib: ", zs.msg ? zs.msg : "unknown error", ")");
    }
    if (ret == Z_MEM_ERROR) fail(path, "data", "out of memory while decompressing");
    // Z_BUF_ERROR with no input left: the stream needs bytes the file does not have.
    if (ret == Z_BUF_ERROR && zs.avail_in == 0 && file_done) break;
  }
  if (!stream_ended) {
    fail(path, "data", "truncated gzip data: the compressed stream ends early (expected ", expected,
         " bytes, got ", std::min(produced, expected), " before the end of file)");
  }
  if (produced != expected) {
    fail(path, "data", produced < expected ? "truncated" : "extra", " data: expected ", expected,
         " bytes after decompression, got ", produced);
  }
}

/// Shortest round-trip text of a double.
std::string formatDouble(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  VOXROAD_ASSERT(ec == std::errc(), "to_chars failed for a double");
  return std::string(buf, end);
}

std::string formatVector(const Vec3& v) {
  return "(" + formatDouble(v.x()) + "," + formatDouble(v.y()) + "," + formatDouble(v.z()) + ")";
}

}  // namespace

OccupancyGrid readNrrd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throwFileError(path, errno != 0 ? errno : ENOENT, "NRRD '", path,
                   "': cannot open the file for reading");
  }
  const Header h = readHeader(in, path);
  if (!h.dimension) fail(path, "dimension", "missing required field");
  if (!h.type_seen) fail(path, "type", "missing required field");
  if (!h.sizes) fail(path, "sizes", "missing required field");
  if (!h.gzip) fail(path, "encoding", "missing required field");
  if (h.direction_spacing && h.spacings) {
    fail(path, "spacings", "given together with 'space directions'; use only one of them");
  }
  if (!h.direction_spacing && !h.spacings) {
    fail(path, "space directions",
         "missing; 'space directions' or 'spacings' must give the voxel size");
  }
  const double res = h.direction_spacing ? *h.direction_spacing : *h.spacings;
  const Vec3 origin = h.origin.value_or(Vec3::Zero());
  // The origin is the centre of voxel (0,0,0); the grid stores the corner.
  const Vec3 corner = origin - Vec3::Constant(0.5 * res);
  const std::array<long long, 3>& s = *h.sizes;
  checkDataLength(in, path,
                  static_cast<std::uint64_t>(s[0]) * static_cast<std::uint64_t>(s[1]) *
                      static_cast<std::uint64_t>(s[2]),
                  *h.gzip);
  OccupancyGrid grid;
  try {
    grid = OccupancyGrid(static_cast<int>(s[0]), static_cast<int>(s[1]), static_cast<int>(s[2]),
                         res, corner);
  } catch (const InputError& e) {
    fail(path, "space directions / space origin", e.what());
  }
  if (*h.gzip) {
    readGzip(in, path, grid.cells());
  } else {
    readRaw(in, path, grid.cells());
  }
  for (std::uint8_t& c : grid.cells()) {
    c = c != 0 ? kOccupied : kFree;
  }
  return grid;
}

void writeNrrd(const OccupancyGrid& grid, const std::string& path, NrrdEncoding encoding) {
  if (grid.size() == 0) throwInputError("NRRD '", path, "': cannot write an empty grid");
  detail::AtomicFile file(path, "NRRD");
  std::ostream& out = file.stream();
  out.imbue(std::locale::classic());  // no digit grouping in "sizes", whatever the global locale
  const double res = grid.resolutionM();
  const Vec3 origin = grid.cornerM() + Vec3::Constant(0.5 * res);
  const std::string r = formatDouble(res);
  out << "NRRD0004\n"
      << "# voxroad occupancy map: 0 free, 1 occupied; space origin is the centre of voxel 0\n"
      << "type: uint8\n"
      << "dimension: 3\n"
      << "space dimension: 3\n"
      << "sizes: " << grid.nx() << " " << grid.ny() << " " << grid.nz() << "\n"
      << "space directions: (" << r << ",0,0) (0," << r << ",0) (0,0," << r << ")\n"
      << "space origin: " << formatVector(origin) << "\n"
      << "encoding: " << (encoding == NrrdEncoding::kGzip ? "gzip" : "raw") << "\n\n";

  const std::vector<std::uint8_t>& cells = grid.cells();
  std::vector<unsigned char> chunk(kChunkBytes);
  std::vector<unsigned char> compressed(encoding == NrrdEncoding::kGzip ? kChunkBytes : 0);
  z_stream zs{};
  if (encoding == NrrdEncoding::kGzip && deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED,
                                                      15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throwInputError("NRRD '", path, "': cannot initialise zlib for writing");
  }
  for (std::size_t begin = 0;; begin += chunk.size()) {
    const std::size_t n = begin < cells.size() ? std::min(chunk.size(), cells.size() - begin) : 0;
    // Cells are written as exactly 0 or 1, even if a caller stored other values.
    for (std::size_t i = 0; i < n; ++i) {
      chunk[i] = cells[begin + i] != kFree ? 1 : 0;
    }
    const bool last = begin + n >= cells.size();
    if (encoding == NrrdEncoding::kRaw) {
      out.write(reinterpret_cast<const char*>(chunk.data()), static_cast<std::streamsize>(n));
    } else {
      zs.next_in = chunk.data();
      zs.avail_in = static_cast<uInt>(n);
      int ret = Z_OK;
      do {
        zs.next_out = compressed.data();
        zs.avail_out = static_cast<uInt>(compressed.size());
        ret = deflate(&zs, last ? Z_FINISH : Z_NO_FLUSH);
        VOXROAD_ASSERT(ret != Z_STREAM_ERROR, "zlib deflate stream error");
        out.write(reinterpret_cast<const char*>(compressed.data()),
                  static_cast<std::streamsize>(compressed.size() - zs.avail_out));
      } while (zs.avail_out == 0 || (last && ret != Z_STREAM_END));
    }
    if (last) break;
  }
  if (encoding == NrrdEncoding::kGzip) deflateEnd(&zs);
  file.commit();
}

}  // namespace voxroad
