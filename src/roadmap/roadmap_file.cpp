#include "voxroad/roadmap/roadmap_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <utility>

#include "internal/atomic_file.hpp"
#include "internal/huge_page_allocator.hpp"
#include "voxroad/error.hpp"
#include "voxroad/version.hpp"

namespace voxroad {

namespace {

constexpr char kMagic[8] = {'V', 'X', 'R', 'D', 'M', 'A', 'P', '\0'};
/// Bytes of the fixed part of a region record (seed, box, interior point, radius, row counts,
/// voxel count and voxel byte length), rows and voxel bytes excluded.
constexpr std::size_t kRegionFixedBytes = 9 * 4 + 4 * 8 + 2 * 4 + 2 * 8;
constexpr std::size_t kRowBytes = 4 * 8;
constexpr std::size_t kEdgeBytes = 2 * 4 + 5 * 8;
constexpr std::size_t kChecksumBytes = 8;
// Header flags (version 4): bit 0, the map is a 2D map (VoxelFrame::isPlanar).
constexpr std::uint32_t kFlag2dMap = 1;
/// A stored normal counts as unit when its length is within this of 1 (the writer stores
/// normals normalised to rounding, ~1e-16).
constexpr double kUnitNormalTolerance = 1e-9;
/// Rows of a bounded polytope in 3D: at least 4.
constexpr std::uint32_t kMinRows = 4;

std::uint64_t fnv1a64(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 14695981039346656037ULL;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ULL;
  }
  return h;
}

/// Little-endian serialisation into a byte buffer.
class Writer {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(v); }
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
  const HugePageVector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  HugePageVector<std::uint8_t> bytes_;
};

/// Bounds-checked little-endian reader; every failure throws InputError naming the file, the
/// problem and the byte offset.
class Reader {
 public:
  Reader(const std::string& path, const HugePageVector<std::uint8_t>& bytes, std::size_t end)
      : path_(path), bytes_(bytes), end_(end) {}

  template <typename... Args>
  [[noreturn]] void fail(const Args&... args) const {
    throwInputError("roadmap file '", path_, "': ", args..., " (at byte offset ", pos_, ")");
  }

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return end_ - pos_; }

  void need(std::size_t n, const char* what) const {
    if (n > remaining()) {
      fail("truncated: ", what, " needs ", n, " bytes but only ", remaining(),
           " remain before the checksum");
    }
  }
  std::uint8_t u8(const char* what) {
    need(1, what);
    return bytes_[pos_++];
  }
  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(bytes_[pos_++]) << (8 * i);
    return v;
  }
  std::int32_t i32(const char* what) { return static_cast<std::int32_t>(u32(what)); }
  std::uint64_t u64(const char* what) {
    need(8, what);
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<std::uint64_t>(bytes_[pos_++]) << (8 * i);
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
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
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
      const std::uint8_t byte = bytes_[pos_++];
      const std::uint64_t part = byte & 0x7F;
      if (shift == 63 && part > 1) fail("varint overflows 64 bits in ", what);
      v |= part << shift;
      if ((byte & 0x80) == 0) return v;
    }
    fail("varint longer than 10 bytes in ", what);
  }
  void skip(std::size_t n) { pos_ += n; }

 private:
  const std::string& path_;
  const HugePageVector<std::uint8_t>& bytes_;
  std::size_t end_;
  std::size_t pos_ = 0;
};

HPolytope readRows(Reader& in, std::uint32_t rows, const char* what) {
  HPolytope::Matrix A(rows, 3);
  Eigen::VectorXd b(rows);
  for (std::uint32_t i = 0; i < rows; ++i) {
    const std::size_t at = in.pos();
    for (int k = 0; k < 3; ++k)
      A(i, k) = in.f64(what);
    b[i] = in.f64(what);
    const double norm = A.row(i).norm();
    if (std::abs(norm - 1.0) > kUnitNormalTolerance) {
      in.fail(what, " row ", i, " (starting at byte ", at, ") has a normal of length ", norm,
              ", expected a unit normal");
    }
  }
  return HPolytope(A, b);
}

bool voxelInside(const Voxel& v, const Vec3i& dims) {
  return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims.x() && v.y < dims.y() && v.z < dims.z();
}

// Reads region `id`; its convex grid (checked: sorted, in the map and the box, holding the seed)
// goes to `voxels`, not to the region.
Region readRegion(Reader& in, std::size_t id, const Vec3i& dims, std::size_t voxel_count,
                  std::vector<std::uint32_t>& voxels) {
  Region r;
  r.seed = in.voxel("region seed");
  if (!voxelInside(r.seed, dims)) {
    in.fail("region ", id, " has its seed (", r.seed.x, ", ", r.seed.y, ", ", r.seed.z,
            ") outside the map");
  }
  r.box.lo = in.voxel("region box");
  r.box.hi = in.voxel("region box");
  if (!voxelInside(r.box.lo, dims) || !voxelInside(r.box.hi, dims) || r.box.lo.x > r.box.hi.x ||
      r.box.lo.y > r.box.hi.y || r.box.lo.z > r.box.hi.z) {
    in.fail("region ", id, " has an empty box or a box outside the map");
  }
  r.interior_point_m = in.vec3("region interior point");
  r.inscribed_radius_m = in.f64("region inscribed radius");
  if (r.inscribed_radius_m < 0.0) {
    in.fail("region ", id, " has a negative inscribed radius ", r.inscribed_radius_m);
  }
  const std::uint32_t raw_rows = in.u32("region raw row count");
  const std::uint32_t rows = in.u32("region row count");
  if (raw_rows < kMinRows || rows < kMinRows || rows > raw_rows) {
    in.fail("region ", id, " has ", raw_rows, " raw and ", rows,
            " irredundant rows; need 4 <= irredundant <= raw");
  }
  in.need((static_cast<std::size_t>(raw_rows) + rows) * kRowBytes, "region rows");
  r.polytope_raw = readRows(in, raw_rows, "region raw polytope");
  r.polytope = readRows(in, rows, "region polytope");

  const std::uint64_t count = in.u64("region voxel count");
  const std::uint64_t bytes = in.u64("region voxel byte length");
  if (bytes > in.remaining()) {
    in.fail("truncated: region ", id, " voxels need ", bytes, " bytes but only ", in.remaining(),
            " remain");
  }
  // Every varint takes at least one byte, so the count is bounded before allocating.
  if (count == 0 || count > bytes) {
    in.fail("region ", id, " has ", count, " voxels in ", bytes, " bytes");
  }
  const std::size_t limit = in.pos() + static_cast<std::size_t>(bytes);
  voxels.resize(static_cast<std::size_t>(count));
  std::uint64_t value = 0;
  // The voxel's coordinates, carried along with the deltas (a division only when a delta
  // leaves the row).
  const auto nx = static_cast<std::uint64_t>(dims.x());
  const auto ny = static_cast<std::uint64_t>(dims.y());
  std::uint64_t x = 0, y = 0, z = 0;
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    const std::uint64_t delta = in.varint(limit, "region voxels");
    if (i > 0 && delta == 0) in.fail("region ", id, " voxels are not strictly increasing");
    if (delta >= voxel_count || value + delta >= voxel_count) {
      in.fail("region ", id, " has a voxel index outside the map (", voxel_count, " voxels)");
    }
    value += delta;
    voxels[i] = static_cast<std::uint32_t>(value);
    x += delta;
    if (x >= nx) {
      y += x / nx;
      x %= nx;
      if (y >= ny) {
        z += y / ny;
        y %= ny;
      }
    }
    if (!r.box.contains(Voxel{static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)})) {
      in.fail("region ", id, " has a voxel outside its box");
    }
  }
  if (in.pos() != limit) in.fail("region ", id, " voxel bytes do not match their length");
  const std::uint64_t seed_linear =
      static_cast<std::uint64_t>(r.seed.x) +
      static_cast<std::uint64_t>(dims.x()) *
          (static_cast<std::uint64_t>(r.seed.y) + static_cast<std::uint64_t>(dims.y()) * r.seed.z);
  if (!std::binary_search(voxels.begin(), voxels.end(), static_cast<std::uint32_t>(seed_linear))) {
    in.fail("region ", id, " does not contain its seed voxel");
  }
  return r;
}

HugePageVector<std::uint8_t> readFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throwInputError("roadmap file '", path, "': is a folder, not a roadmap file");
  }
  std::ifstream file(path, std::ios::binary);
  if (!file) throwInputError("roadmap file '", path, "': cannot open for reading");
  // One read of the whole file when its size is known (a regular file); byte by byte when it
  // cannot seek (a pipe).
  HugePageVector<std::uint8_t> bytes;
  std::streamoff size = -1;
  if (file.seekg(0, std::ios::end)) size = file.tellg();
  if (size >= 0 && file.seekg(0, std::ios::beg)) {
    bytes.resize(static_cast<std::size_t>(size));
    file.read(reinterpret_cast<char*>(bytes.data()), size);
    if (file.gcount() != size) throwInputError("roadmap file '", path, "': read error");
  } else {
    file.clear();
    bytes.assign(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  }
  if (file.bad()) throwInputError("roadmap file '", path, "': read error");
  return bytes;
}

}  // namespace

void saveRoadmap(const Roadmap& roadmap, const std::string& path) {
  const MapInfo& m = roadmap.map();
  const std::size_t voxel_count = m.frame.voxelCount();
  VOXROAD_ASSERT(roadmap.occupancyBits().size() == (voxel_count + 63) / 64,
                 "occupancy bits do not match the map size");
  VOXROAD_ASSERT(boost::num_vertices(roadmap.graph()) == roadmap.regions().size(),
                 "graph and regions disagree");
  if (!roadmap.hasGrids()) {
    throwInputError("roadmap file '", path,
                    "': the roadmap was loaded without its grids (RoadmapLoadOptions::keep_voxels "
                    "= false) and cannot be saved");
  }
  for (std::size_t id = 0; id < roadmap.regions().size(); ++id) {
    if (roadmap.regions()[id].voxels.empty()) {
      throwInputError("roadmap file '", path, "': region ", id, " has no grid voxels");
    }
  }
  Writer out;
  for (char c : kMagic)
    out.u8(static_cast<std::uint8_t>(c));
  out.u32(kRoadmapFormatVersion);
  out.u32(m.frame.isPlanar() ? kFlag2dMap : 0);
  for (int k = 0; k < 3; ++k)
    out.i32(m.frame.dims()[k]);
  out.f64(m.frame.resolutionM());
  out.vec3(m.frame.cornerM());
  out.f64(m.robot.radius_m);
  out.string(m.source);
  out.string(toString(m.unknown_policy));
  out.string(std::string("voxroad ") + kVersion);

  // Robot body (version 3).
  out.u8(static_cast<std::uint8_t>(m.robot.shape));
  out.u8(0);
  out.u8(0);
  out.u8(0);
  out.vec3(m.robot.half_extents_m);
  out.f64(m.robot.height_m);

  const DecompositionOptions& d = roadmap.decomposition();
  out.u8(d.mode == ExpansionMode::kLegacy ? 0 : 1);
  out.u8(d.remove_redundant ? 1 : 0);
  out.u8(d.compute_interior_point ? 1 : 0);
  out.u8(0);
  out.i32(d.max_expansions);

  // Cover options (version 2): all zero when not recorded.
  const std::optional<CoverOptions>& c = roadmap.cover();
  VOXROAD_ASSERT(!c || (c->decomposition.mode == d.mode &&
                        c->decomposition.max_expansions == d.max_expansions),
                 "the cover options' decomposition differs from the roadmap's");
  out.u8(c ? 1 : 0);
  out.u8(c && c->seeding == SeedingStrategy::kScanOrder ? 1 : 0);
  out.u8(c ? static_cast<std::uint8_t>((c->prune_redundant ? 1 : 0) |
                                       (c->legacy_candidates ? 2 : 0) | (c->centre_repair ? 4 : 0))
           : 0);
  out.u8(0);
  out.i32(c ? c->legacy_max_expansions : 0);
  out.i32(c ? c->centre_repair_expansions : 0);
  out.f64(c ? c->centre_coverage_goal : 0.0);

  // Occupancy: run lengths alternating free / occupied, starting with free.
  out.u64(voxel_count);
  const std::size_t occupancy = out.beginBlock();
  bool occupied = false;
  std::uint64_t run = 0;
  for (std::size_t i = 0; i < voxel_count; ++i) {
    if (roadmap.isOccupied(i) != occupied) {
      out.varint(run);
      occupied = !occupied;
      run = 0;
    }
    ++run;
  }
  out.varint(run);
  out.endBlock(occupancy);

  // At most 5 bytes per voxel delta, fixed fields and rows per region, 48 bytes per edge.
  std::size_t upper = 16 + kEdgeBytes * boost::num_edges(roadmap.graph());
  for (const Region& r : roadmap.regions()) {
    upper += kRegionFixedBytes + 64 + 5 * r.voxels.size() +
             kRowBytes * static_cast<std::size_t>(r.polytope_raw.rows() + r.polytope.rows());
  }
  out.reserveMore(upper);

  out.u64(roadmap.regions().size());
  for (const Region& r : roadmap.regions()) {
    out.voxel(r.seed);
    out.voxel(r.box.lo);
    out.voxel(r.box.hi);
    out.vec3(r.interior_point_m);
    out.f64(r.inscribed_radius_m);
    out.u32(static_cast<std::uint32_t>(r.polytope_raw.rows()));
    out.u32(static_cast<std::uint32_t>(r.polytope.rows()));
    out.rows(r.polytope_raw);
    out.rows(r.polytope);
    out.u64(r.voxels.size());
    const std::size_t voxels = out.beginBlock();
    std::uint32_t previous = 0;
    for (std::size_t i = 0; i < r.voxels.size(); ++i) {
      VOXROAD_ASSERT(i == 0 || r.voxels[i] > previous, "region voxels not strictly sorted");
      out.varint(r.voxels[i] - previous);
      previous = r.voxels[i];
    }
    out.endBlock(voxels);
  }

  // Edges sorted by (u, v) with u < v, so the file does not depend on Boost's edge order.
  std::vector<std::pair<std::pair<std::uint32_t, std::uint32_t>, const RegionEdge*>> edges;
  for (auto [it, end] = boost::edges(roadmap.graph()); it != end; ++it) {
    auto u = static_cast<std::uint32_t>(boost::source(*it, roadmap.graph()));
    auto v = static_cast<std::uint32_t>(boost::target(*it, roadmap.graph()));
    if (u > v) std::swap(u, v);
    edges.push_back({{u, v}, &roadmap.graph()[*it]});
  }
  std::sort(edges.begin(), edges.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  out.u64(edges.size());
  for (const auto& [uv, e] : edges) {
    out.u32(uv.first);
    out.u32(uv.second);
    out.vec3(e->witness_m);
    out.f64(e->overlap_radius_m);
    out.f64(e->length_m);
  }
  out.u64(fnv1a64(out.bytes().data(), out.bytes().size()));
  const HugePageVector<std::uint8_t>& bytes = out.bytes();

  detail::writeFileAtomically(path, "roadmap file", bytes.data(), bytes.size());
}

Roadmap loadRoadmap(const std::string& path, std::uint32_t* version_out,
                    const RoadmapLoadOptions& options) {
  const HugePageVector<std::uint8_t> bytes = readFile(path);
  constexpr std::size_t kPrefix = sizeof kMagic + 4;
  if (bytes.size() < kPrefix || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    if (bytes.size() >= sizeof kMagic && std::memcmp(bytes.data(), kMagic, sizeof kMagic) == 0) {
      throwInputError("roadmap file '", path, "': truncated: ", bytes.size(),
                      " bytes, too short for the header");
    }
    throwInputError("roadmap file '", path,
                    "': wrong magic, not a voxroad roadmap (expected \"VXRDMAP\\0\")");
  }
  if (bytes.size() < kPrefix + kChecksumBytes) {
    throwInputError("roadmap file '", path, "': truncated: ", bytes.size(),
                    " bytes, too short for the header");
  }
  Reader in(path, bytes, bytes.size() - kChecksumBytes);
  in.skip(sizeof kMagic);
  const std::uint32_t version = in.u32("version");
  if (version > kRoadmapFormatVersion) {
    throwInputError("roadmap file '", path, "': newer version ", version,
                    ", this build reads up to ", kRoadmapFormatVersion);
  }
  if (version == 0) throwInputError("roadmap file '", path, "': invalid version 0");
  const std::uint32_t flags = in.u32("flags");
  if (version < 4 && flags != 0) in.fail("reserved flags must be 0");
  if ((flags & ~kFlag2dMap) != 0) in.fail("unknown flags ", flags, " (bit 0, a 2D map, is known)");

  RoadmapContent rm;
  MapInfo& m = rm.map;
  Vec3i dims;
  for (int k = 0; k < 3; ++k) {
    dims[k] = in.i32("map dims");
    if (dims[k] <= 0) in.fail("map dimension ", k, " must be positive, got ", dims[k]);
  }
  const std::uint64_t voxel_count = static_cast<std::uint64_t>(dims.x()) *
                                    static_cast<std::uint64_t>(dims.y()) *
                                    static_cast<std::uint64_t>(dims.z());
  if (voxel_count > std::numeric_limits<std::uint32_t>::max()) {
    in.fail("map has ", voxel_count, " voxels, more than 32-bit voxel indices allow");
  }
  const double resolution_m = in.f64("resolution_m");
  if (!(resolution_m > 0.0)) in.fail("resolution_m must be positive, got ", resolution_m);
  const Vec3 corner_m = in.vec3("corner_m");
  try {
    m.frame = VoxelFrame(dims, resolution_m, corner_m, "map frame");
    if ((flags & kFlag2dMap) != 0) m.frame = m.frame.asPlanar();
  } catch (const InputError& e) {
    in.fail(e.what());
  }
  const double radius_m = in.f64("robot radius_m");
  if (radius_m < 0.0) in.fail("robot radius_m must be >= 0, got ", radius_m);
  m.source = in.string("source string");
  const std::string unknown = in.string("unknown policy string");
  if (unknown != "occupied" && unknown != "free") {
    in.fail("unknown policy must be 'occupied' or 'free', got '", unknown, "'");
  }
  m.unknown_policy = parseUnknownPolicy(unknown);
  if (version >= 3) {
    rm.writer = in.string("writer string");
    const std::uint8_t shape = in.u8("robot shape");
    if (shape > static_cast<std::uint8_t>(RobotShape::kCylinder)) {
      in.fail("robot shape must be 0 to 3, got ", static_cast<int>(shape));
    }
    for (int k = 0; k < 3; ++k) {
      if (in.u8("reserved robot byte") != 0) in.fail("reserved robot bytes must be 0");
    }
    m.robot.shape = static_cast<RobotShape>(shape);
    m.robot.radius_m = radius_m;
    m.robot.half_extents_m = in.vec3("robot half_extents_m");
    m.robot.height_m = in.f64("robot height_m");
    try {
      m.robot.validate();
    } catch (const InputError& e) {
      in.fail("invalid robot body: ", e.what());
    }
  } else {
    // Versions 1-2 record a sphere radius, applied by voxel centre distance.
    m.robot = RobotBody::sphere(radius_m);
    m.robot_clearance_exact = radius_m == 0.0;
  }

  DecompositionOptions& d = rm.decomposition;
  const std::uint8_t mode = in.u8("expansion mode");
  if (mode > 1) in.fail("expansion mode must be 0 or 1, got ", static_cast<int>(mode));
  d.mode = mode == 0 ? ExpansionMode::kLegacy : ExpansionMode::kShapeAware;
  d.remove_redundant = in.flag("remove_redundant");
  d.compute_interior_point = in.flag("compute_interior_point");
  if (in.u8("reserved options byte") != 0) in.fail("reserved options byte must be 0");
  d.max_expansions = in.i32("max_expansions");
  try {
    d.validate();
  } catch (const InputError& e) {
    in.fail("invalid decomposition options: ", e.what());
  }

  if (version >= 2) {
    const bool recorded = in.flag("cover options flag");
    CoverOptions c;
    c.decomposition = d;
    const std::uint8_t seeding = in.u8("seeding");
    if (seeding > 1 || (!recorded && seeding != 0)) {
      in.fail("seeding must be ", recorded ? "0 or 1" : "0 (options not recorded)", ", got ",
              static_cast<int>(seeding));
    }
    const std::uint8_t flags = in.u8("cover flags");
    if (flags > 7 || (!recorded && flags != 0)) {
      in.fail("cover flags must be ", recorded ? "below 8" : "0 (options not recorded)", ", got ",
              static_cast<int>(flags));
    }
    if (in.u8("reserved cover byte") != 0) in.fail("reserved cover byte must be 0");
    c.legacy_max_expansions = in.i32("legacy_max_expansions");
    c.centre_repair_expansions = in.i32("centre_repair_expansions");
    c.centre_coverage_goal = in.f64("centre_coverage_goal");
    if (!recorded) {
      if (c.legacy_max_expansions != 0 || c.centre_repair_expansions != 0 ||
          c.centre_coverage_goal != 0.0) {
        in.fail(
            "cover options not recorded but legacy_max_expansions, "
            "centre_repair_expansions or centre_coverage_goal is not 0");
      }
    } else {
      c.seeding = seeding == 0 ? SeedingStrategy::kMaxClearance : SeedingStrategy::kScanOrder;
      c.prune_redundant = (flags & 1) != 0;
      c.legacy_candidates = (flags & 2) != 0;
      c.centre_repair = (flags & 4) != 0;
      try {
        c.validate();
      } catch (const InputError& e) {
        in.fail("invalid cover options: ", e.what());
      }
      rm.cover = c;
    }
  }

  if (in.u64("occupancy voxel count") != voxel_count) {
    in.fail("occupancy voxel count does not match the map dims (", voxel_count, " voxels)");
  }
  const std::uint64_t rle_bytes = in.u64("occupancy byte length");
  if (rle_bytes > in.remaining()) {
    in.fail("truncated: occupancy needs ", rle_bytes, " bytes but only ", in.remaining(),
            " remain");
  }
  const std::size_t rle_end = in.pos() + static_cast<std::size_t>(rle_bytes);
  rm.occupancy_bits.assign(static_cast<std::size_t>((voxel_count + 63) / 64), 0);
  std::uint64_t filled = 0;
  bool occupied = false;
  bool first = true;
  while (filled < voxel_count) {
    const std::uint64_t run = in.varint(rle_end, "occupancy runs");
    if (run > voxel_count - filled) in.fail("occupancy runs exceed the map size");
    if (run == 0 && !first) in.fail("occupancy has an empty run after the first");
    if (occupied) {
      for (std::uint64_t i = filled; i < filled + run; ++i) {
        rm.occupancy_bits[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
      }
    }
    filled += run;
    occupied = !occupied;
    first = false;
  }
  if (in.pos() != rle_end) in.fail("occupancy runs do not fill their byte length exactly");

  const std::uint64_t region_count = in.u64("region count");
  if (region_count > in.remaining() / kRegionFixedBytes) {
    in.fail("region count ", region_count, " does not fit the remaining ", in.remaining(),
            " bytes");
  }
  rm.regions.reserve(static_cast<std::size_t>(region_count));
  std::vector<std::uint32_t> voxels;
  for (std::size_t id = 0; id < region_count; ++id) {
    rm.regions.push_back(readRegion(in, id, dims, static_cast<std::size_t>(voxel_count), voxels));
    for (std::uint32_t v : voxels) {
      if ((rm.occupancy_bits[v / 64] >> (v % 64)) & 1U)
        in.fail("region ", id, " contains occupied voxel ", v);
    }
    if (options.keep_voxels) rm.regions.back().voxels.swap(voxels);
  }

  const std::uint64_t edge_count = in.u64("edge count");
  if (edge_count > in.remaining() / kEdgeBytes) {
    in.fail("edge count ", edge_count, " does not fit the remaining ", in.remaining(), " bytes");
  }
  std::vector<RegionEdgeRecord> edges;
  edges.reserve(static_cast<std::size_t>(edge_count));
  std::pair<std::uint32_t, std::uint32_t> previous{0, 0};
  for (std::uint64_t i = 0; i < edge_count; ++i) {
    const std::uint32_t u = in.u32("edge endpoint");
    const std::uint32_t v = in.u32("edge endpoint");
    if (u >= v || v >= region_count) {
      in.fail("edge ", i, " has endpoints (", u, ", ", v, "); need u < v < region count ",
              region_count);
    }
    if (i > 0 && !(previous < std::make_pair(u, v))) {
      in.fail("edge ", i, " is out of order or a duplicate");
    }
    previous = {u, v};
    RegionEdge e;
    e.witness_m = in.vec3("edge witness");
    e.overlap_radius_m = in.f64("edge overlap radius");
    e.length_m = in.f64("edge length");
    if (e.overlap_radius_m < 0.0 || e.length_m < 0.0) {
      in.fail("edge ", i, " has a negative radius or length");
    }
    edges.push_back({u, v, e});
  }
  if (in.remaining() != 0) {
    in.fail(in.remaining(), " unexpected bytes before the checksum");
  }
  std::uint64_t stored = 0;
  for (int i = 0; i < 8; ++i) {
    stored |= static_cast<std::uint64_t>(bytes[bytes.size() - kChecksumBytes + i]) << (8 * i);
  }
  if (stored != fnv1a64(bytes.data(), bytes.size() - kChecksumBytes)) {
    throwInputError("roadmap file '", path, "': checksum mismatch (file corrupted)");
  }
  rm.edges = std::move(edges);
  if (version_out) *version_out = version;
  try {
    return Roadmap(std::move(rm));
  } catch (const InputError& e) {
    throwInputError("roadmap file '", path, "': ", e.what());
  }
}

}  // namespace voxroad
