#include "voxroad/cover/tile_bytes.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#include "voxroad/error.hpp"
#include "voxroad/version.hpp"

namespace voxroad {
namespace {

// The tag: the format of these bytes and the voxroad version that wrote them (3: the tiles are
// TileLayout's equal cores).
std::string tag() {
  return std::string("voxroad tiles 3 ") + kVersion;
}

class Writer {
 public:
  explicit Writer(std::string& out) : out_(out) {}
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>, "raw bytes");
    const auto* p = reinterpret_cast<const char*>(&value);
    out_.append(p, sizeof(T));
  }
  template <class T>
  void putArray(const T* data, std::size_t count) {
    put(static_cast<std::uint64_t>(count));
    out_.append(reinterpret_cast<const char*>(data), count * sizeof(T));
  }
  void putVarint(std::uint64_t v) {
    while (v >= 0x80) {
      out_.push_back(static_cast<char>(v | 0x80));
      v >>= 7;
    }
    out_.push_back(static_cast<char>(v));
  }
  // A grid's runs (a convex grid is one run per row of its box): the run count, then per run
  // the gap from the previous run's end and the length.
  void putVoxelRuns(const VoxelRuns& voxels) {
    putVarint(voxels.runs().size());
    std::uint64_t end = 0;  // one past the previous run
    for (const VoxelRuns::Run& run : voxels.runs()) {
      putVarint(run.first - end);
      putVarint(run.count);
      end = run.end();
    }
  }
  void putVec(const Vec3& v) {
    put(v.x());
    put(v.y());
    put(v.z());
  }
  void putPolytope(const HPolytope& p) {
    put(static_cast<std::uint32_t>(p.rows()));
    out_.append(reinterpret_cast<const char*>(p.A().data()), sizeof(double) * 3 * p.rows());
    out_.append(reinterpret_cast<const char*>(p.b().data()), sizeof(double) * p.rows());
  }

 private:
  std::string& out_;
};

class Reader {
 public:
  explicit Reader(const std::string& in) : p_(in.data()), end_(in.data() + in.size()) {}
  template <class T>
  T get() {
    T value;
    take(&value, sizeof(T));
    return value;
  }
  template <class T>
  std::vector<T> getArray() {
    const auto count = get<std::uint64_t>();
    if (count > static_cast<std::uint64_t>(end_ - p_) / sizeof(T)) fail("an array past the end");
    std::vector<T> v(static_cast<std::size_t>(count));
    take(v.data(), v.size() * sizeof(T));
    return v;
  }
  std::uint64_t getVarint() {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      const auto byte = static_cast<std::uint8_t>(get<char>());
      v |= std::uint64_t{byte & 0x7FU} << shift;
      if ((byte & 0x80U) == 0) return v;
    }
    fail("a varint past 64 bits");
  }
  VoxelRuns getVoxelRuns() {
    const std::uint64_t count = getVarint();
    if (count > static_cast<std::uint64_t>(end_ - p_) / 2) fail("a run count past the end");
    VoxelRuns out;
    std::uint64_t end = 0;
    constexpr std::uint64_t kLimit = std::uint64_t{1} << 32;  // one past the largest index
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::uint64_t gap = getVarint();
      const std::uint64_t length = getVarint();
      // Each run starts past the previous one's end and ends by 2^32 (no sum can wrap).
      if ((i > 0 && gap == 0) || gap >= kLimit - end || length == 0 ||
          length > kLimit - (end + gap)) {
        fail("a voxel run");
      }
      const std::uint64_t start = end + gap;
      out.appendRun(static_cast<std::uint32_t>(start), static_cast<std::uint32_t>(length));
      end = start + length;
    }
    return out;
  }
  Vec3 getVec() {
    const auto x = get<double>();
    const auto y = get<double>();
    return Vec3(x, y, get<double>());
  }
  HPolytope getPolytope() {
    const auto rows = get<std::uint32_t>();
    if (rows > static_cast<std::uint64_t>(end_ - p_) / (4 * sizeof(double))) {
      fail("a polytope past the end");
    }
    HPolytope::Matrix A(rows, 3);
    Eigen::VectorXd b(rows);
    take(A.data(), sizeof(double) * 3 * rows);
    take(b.data(), sizeof(double) * rows);
    for (Eigen::Index r = 0; r < A.rows(); ++r) {
      if (!(std::abs(A.row(r).norm() - 1.0) <= 1e-9) || !std::isfinite(b[r])) {
        fail("a polytope row that is not a unit normal and a finite offset");
      }
    }
    return rows == 0 ? HPolytope() : HPolytope::fromUnitRows(A, b);
  }
  bool done() const { return p_ == end_; }
  [[noreturn]] static void fail(const char* what) {
    throwInputError("covered tiles: malformed bytes (", what, ")");
  }

 private:
  void take(void* out, std::size_t n) {
    if (n > static_cast<std::size_t>(end_ - p_)) fail("truncated");
    if (n == 0) return;  // an empty polytope's arrays have no storage to copy into
    std::memcpy(out, p_, n);
    p_ += n;
  }
  const char* p_;
  const char* end_;
};

void putRegion(Writer& w, const Region& r) {
  w.put(r.seed);
  w.put(r.box);
  w.putVoxelRuns(r.voxels);
  w.putPolytope(r.polytope_raw);
  w.putPolytope(r.polytope);
  w.put(static_cast<std::uint8_t>(r.shape.has_value()));
  if (r.shape) {
    for (const RegionShape::Chamfer& c : r.shape->chamfers) {
      w.put(c.slope);
      w.put(c.steep);
      w.put(c.creator);
      w.put(c.anchor);
    }
  }
  w.putVec(r.interior_point_m);
  w.put(r.inscribed_radius_m);
}

Region getRegion(Reader& in) {
  Region r;
  r.seed = in.get<Voxel>();
  r.box = in.get<VoxelBox>();
  r.voxels = in.getVoxelRuns();
  r.polytope_raw = in.getPolytope();
  r.polytope = in.getPolytope();
  if (in.get<std::uint8_t>() != 0) {
    RegionShape shape;
    for (RegionShape::Chamfer& c : shape.chamfers) {
      c.slope = in.get<std::int32_t>();
      c.steep = in.get<std::uint8_t>();
      c.creator = in.get<std::uint8_t>();
      c.anchor = in.get<std::array<std::int32_t, 2>>();
    }
    r.shape = shape;
  }
  r.interior_point_m = in.getVec();
  r.inscribed_radius_m = in.get<double>();
  return r;
}

}  // namespace

std::string encodeCoveredTiles(const CoveredTiles& covered) {
  VOXROAD_ASSERT(covered.regions.size() == covered.tiles.size() &&
                     covered.stats.size() == covered.tiles.size(),
                 "one region list and one figure set per tile");
  std::string out;
  Writer w(out);
  const std::string t = tag();
  w.putArray(t.data(), t.size());
  w.put(static_cast<std::uint64_t>(covered.tiles.size()));
  for (std::size_t k = 0; k < covered.tiles.size(); ++k) {
    const CoverStats& s = covered.stats[k];
    w.put(static_cast<std::int32_t>(covered.tiles[k]));
    w.put(s.free_voxels);
    w.put(static_cast<std::int32_t>(s.candidates_grown));
    w.put(static_cast<std::int32_t>(s.regions_pruned));
    w.put(s.centre_coverage);
    w.put(static_cast<std::uint64_t>(covered.regions[k].size()));
    for (const Region& r : covered.regions[k])
      putRegion(w, r);
  }
  return out;
}

CoveredTiles decodeCoveredTiles(const std::string& bytes) {
  Reader in(bytes);
  const std::vector<char> t = in.getArray<char>();
  if (std::string(t.begin(), t.end()) != tag()) {
    throwInputError("covered tiles: written by '", std::string(t.begin(), t.end()), "', this is '",
                    tag(), "'");
  }
  CoveredTiles covered;
  const auto count = in.get<std::uint64_t>();
  if (count > bytes.size()) Reader::fail("a tile count past the end");
  for (std::uint64_t k = 0; k < count; ++k) {
    covered.tiles.push_back(in.get<std::int32_t>());
    CoverStats s;
    s.free_voxels = in.get<std::int64_t>();
    s.candidates_grown = in.get<std::int32_t>();
    s.regions_pruned = in.get<std::int32_t>();
    s.centre_coverage = in.get<double>();
    covered.stats.push_back(s);
    const auto regions = in.get<std::uint64_t>();
    if (regions > bytes.size()) Reader::fail("a region count past the end");
    std::vector<Region> list;
    list.reserve(static_cast<std::size_t>(regions));
    for (std::uint64_t i = 0; i < regions; ++i)
      list.push_back(getRegion(in));
    covered.regions.push_back(std::move(list));
  }
  if (!in.done()) Reader::fail("trailing bytes");
  return covered;
}

}  // namespace voxroad
