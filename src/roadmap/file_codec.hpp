// Internal: the byte-level pieces of the roadmap file (docs/roadmap-format.md) that every format
// version shares: little-endian writing and bounds-checked reading, varints, the checksum, the
// header up to the cover options and the occupancy run list.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "internal/huge_page_allocator.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::file_codec {

inline constexpr char kMagic[8] = {'V', 'X', 'R', 'D', 'M', 'A', 'P', '\0'};
/// Magic and version.
inline constexpr std::size_t kPrefixBytes = sizeof kMagic + 4;
/// Header flags (version 4 on): bit 0, the map is a 2D map (VoxelFrame::isPlanar).
inline constexpr std::uint32_t kFlag2dMap = 1;
/// Bytes of the header before its three strings (magic to the robot radius).
inline constexpr std::size_t kHeaderFixedBytes = 68;
/// Bytes of the header after the writer string: robot body, decomposition and cover options
/// (version 5: and the cover's tile size; version 6 on: and the build record).
inline constexpr std::size_t kHeaderTailBytes = 36 + 8 + 20;
inline constexpr std::size_t kHeaderTailBytesV5 = kHeaderTailBytes + 4;
inline constexpr std::size_t kHeaderTailBytesV6 = kHeaderTailBytesV5 + 16;
/// Flags of the version-6 build record: the graph options, the bridge count are recorded.
inline constexpr std::uint8_t kRecordedGraph = 1;
inline constexpr std::uint8_t kRecordedBridges = 2;
/// Bit of the build record's graph option byte (version 7): the edges include contact edges.
inline constexpr std::uint8_t kGraphContactEdges = 1;

/// FNV-1a 64 of `size` bytes, continuing from `h`.
inline std::uint64_t fnv1a64(const std::uint8_t* data, std::size_t size,
                             std::uint64_t h = 14695981039346656037ULL) {
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ULL;
  }
  return h;
}

inline std::uint64_t zigzag(std::int64_t v) {
  return (static_cast<std::uint64_t>(v) << 1) ^ static_cast<std::uint64_t>(v >> 63);
}
inline std::int64_t unzigzag(std::uint64_t v) {
  return static_cast<std::int64_t>(v >> 1) ^ -static_cast<std::int64_t>(v & 1);
}

using Bytes = HugePageVector<std::uint8_t>;

/// Little-endian serialisation into a byte buffer.
class Writer {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i)
      bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i)
      bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void f64(double v) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    u64(bits);
  }
  void vec3(const Vec3& v) {
    for (int k = 0; k < 3; ++k)
      f64(v[k]);
  }
  void voxel(const Voxel& v) {
    i32(v.x);
    i32(v.y);
    i32(v.z);
  }
  void string(const std::string& s) {
    VOXROAD_ASSERT(s.size() <= std::numeric_limits<std::uint32_t>::max(), "string too long");
    u32(static_cast<std::uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  void rows(const HPolytope& p) {
    for (int i = 0; i < p.rows(); ++i) {
      for (int k = 0; k < 3; ++k)
        f64(p.A()(i, k));
      f64(p.b()[i]);
    }
  }
  /// Appends an unsigned LEB128 varint.
  void varint(std::uint64_t v) {
    while (v >= 0x80) {
      bytes_.push_back(static_cast<std::uint8_t>(v | 0x80));
      v >>= 7;
    }
    bytes_.push_back(static_cast<std::uint8_t>(v));
  }
  void svarint(std::int64_t v) { varint(zigzag(v)); }
  void append(const std::uint8_t* data, std::size_t size) {
    bytes_.insert(bytes_.end(), data, data + size);
  }
  void zeros(std::size_t count) { bytes_.resize(bytes_.size() + count, 0); }
  /// Starts a length-prefixed (u64) block: returns where its length goes (endBlock fills it).
  std::size_t beginBlock() {
    u64(0);
    return bytes_.size();
  }
  void endBlock(std::size_t start) {
    const std::uint64_t length = bytes_.size() - start;
    for (int i = 0; i < 8; ++i)
      bytes_[start - 8 + static_cast<std::size_t>(i)] =
          static_cast<std::uint8_t>(length >> (8 * i));
  }
  /// Capacity for what is still to come (pages are only touched when written).
  void reserveMore(std::size_t bytes) { bytes_.reserve(bytes_.size() + bytes); }
  std::size_t size() const { return bytes_.size(); }
  const Bytes& bytes() const { return bytes_; }
  Bytes& bytes() { return bytes_; }

 private:
  Bytes bytes_;
};

/// Bounds-checked little-endian reader over `size` bytes; every failure throws InputError
/// naming the file, the problem and where: the byte offset in the file (`base` + position), or
/// the position in a decoded section (`section` names it).
class Reader {
 public:
  Reader(const std::string& path, const std::uint8_t* data, std::size_t size, std::size_t base = 0,
         const char* section = nullptr)
      : path_(path), data_(data), end_(size), base_(base), section_(section) {}

  template <typename... Args>
  [[noreturn]] void fail(const Args&... args) const {
    if (section_) {
      throwInputError("roadmap file '", path_, "': ", args..., " (at byte ", pos_, " of the ",
                      section_, " section, decoded)");
    }
    throwInputError("roadmap file '", path_, "': ", args..., " (at byte offset ", base_ + pos_,
                    ")");
  }

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return end_ - pos_; }
  const std::uint8_t* here() const { return data_ + pos_; }

  void need(std::size_t n, const char* what) const {
    if (n > remaining()) {
      fail("truncated: ", what, " needs ", n, " bytes but only ", remaining(), " remain",
           section_ ? "" : " before the checksum");
    }
  }
  std::uint8_t u8(const char* what) {
    need(1, what);
    return data_[pos_++];
  }
  std::uint16_t u16(const char* what) {
    need(2, what);
    const auto v = static_cast<std::uint16_t>(data_[pos_] | (data_[pos_ + 1] << 8));
    pos_ += 2;
    return v;
  }
  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(data_[pos_++]) << (8 * i);
    return v;
  }
  std::int32_t i32(const char* what) { return static_cast<std::int32_t>(u32(what)); }
  std::uint64_t u64(const char* what) {
    need(8, what);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<std::uint64_t>(data_[pos_++]) << (8 * i);
    return v;
  }
  /// A finite double.
  double f64(const char* what) {
    const std::size_t at = pos_;
    const std::uint64_t bits = u64(what);
    double v = 0.0;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) {
      pos_ = at;
      fail(what, " is not finite");
    }
    return v;
  }
  Vec3 vec3(const char* what) {
    Vec3 v;
    for (int k = 0; k < 3; ++k)
      v[k] = f64(what);
    return v;
  }
  Voxel voxel(const char* what) {
    Voxel v;
    v.x = i32(what);
    v.y = i32(what);
    v.z = i32(what);
    return v;
  }
  std::string string(const char* what) {
    const std::uint32_t n = u32(what);
    need(n, what);
    std::string s(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
    return s;
  }
  bool flag(const char* what) {
    const std::uint8_t v = u8(what);
    if (v > 1) {
      --pos_;
      fail(what, " must be 0 or 1, got ", static_cast<int>(v));
    }
    return v == 1;
  }
  /// An unsigned LEB128 varint that must end before `limit` and fit 64 bits.
  std::uint64_t varint(std::size_t limit, const char* what) {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      if (pos_ >= limit) fail("truncated varint in ", what);
      const std::uint8_t byte = data_[pos_++];
      const std::uint64_t part = byte & 0x7F;
      if (shift == 63 && part > 1) fail("varint overflows 64 bits in ", what);
      v |= part << shift;
      if ((byte & 0x80) == 0) return v;
    }
    fail("varint longer than 10 bytes in ", what);
  }
  std::uint64_t varint(const char* what) { return varint(end_, what); }
  /// A varint that must be <= max.
  std::uint64_t varintAtMost(std::uint64_t max, const char* what) {
    const std::uint64_t v = varint(what);
    if (v > max) fail(what, " is ", v, ", more than ", max);
    return v;
  }
  std::int64_t svarint(const char* what) { return unzigzag(varint(what)); }
  void skip(std::size_t n) { pos_ += n; }

 private:
  const std::string& path_;
  const std::uint8_t* data_;
  std::size_t end_;
  std::size_t base_;
  const char* section_;
  std::size_t pos_ = 0;
};

/// Writes the header from the magic to the cover options (docs/roadmap-format.md, "Header" to
/// "Cover options") for format `version`.
void writeHeader(Writer& out, const Roadmap& roadmap, std::uint32_t version);

/// Reads the header after the magic and the version: flags, map, strings, robot body,
/// decomposition and cover options, into `rm` (map, writer, decomposition, cover).
void readHeader(Reader& in, std::uint32_t version, RoadmapContent& rm);

/// Appends the occupancy run list (varints; free, occupied, free, ...).
void writeOccupancyRuns(Writer& out, const Roadmap& roadmap);

/// Reads the occupancy run list of exactly the bytes [in.pos(), limit) into rm.occupancy_bits
/// (rm.map.frame must be set).
void readOccupancyRuns(Reader& in, std::size_t limit, RoadmapContent& rm);

/// Rows of a polytope stored as numbers: `rows` rows of four f64, unit normals checked and
/// kept bit for bit.
HPolytope readRows(Reader& in, std::uint32_t rows, const char* what);

}  // namespace voxroad::file_codec
