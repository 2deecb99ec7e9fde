// The roadmap file, versions 5-6 (docs/roadmap-format.md): a checksummed header with a table of
// sections, then the sections (occupancy, regions, edges, grid blocks), each checksummed and
// deflated when that is smaller. Regions are stored as the integers they were made of.
#include "voxroad/roadmap/roadmap_file.hpp"

#include <libdeflate.h>
#include <zlib.h>
#include <cerrno>

#include <algorithm>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <new>
#include <optional>
#include <utility>
#include <vector>

#include "graph/witness_lattice.hpp"
#include "internal/atomic_file.hpp"
#include "internal/bit_array.hpp"
#include "internal/run_on_threads.hpp"
#include "roadmap/file_codec.hpp"
#include "roadmap/lazy_grids.hpp"
#include "roadmap/roadmap_access.hpp"
#include "roadmap/roadmap_file_v4.hpp"
#include "voxroad/decomp/convex_grid.hpp"

namespace voxroad {

namespace {

using file_codec::Bytes;
using file_codec::Reader;
using file_codec::Writer;

enum class SectionKind : std::uint8_t { kOccupancy = 1, kRegions = 2, kEdges = 3, kGrids = 4 };
enum class Encoding : std::uint8_t { kStored = 0, kDeflate = 1 };

constexpr std::size_t kSectionEntryBytes = 40;
constexpr std::size_t kChecksumBytes = 8;
/// Deflate expands at most 1032 times (zlib's technical details); a decoded length above this
/// bound is refused before anything is allocated for it.
constexpr std::uint64_t kMaxInflateRatio = 1032;
/// A grid block closes after this many regions or decoded bytes: a reader of one region's
/// grid needs its block only.
constexpr std::size_t kGridBlockRegions = 4096;
constexpr std::size_t kGridBlockBytes = 256 * 1024;
/// Fewest bytes of a region record, an edge record and a grid.
constexpr std::size_t kMinRegionBytes = 13;
constexpr std::size_t kMinEdgeBytes = 7;
constexpr std::size_t kMinGridBytes = 2;
/// Rows of a bounded polytope in 3D: at least 4; rows stored as numbers: at most this many.
constexpr std::uint64_t kMinRows = 4;
constexpr std::uint64_t kMaxRows = 4096;
constexpr std::size_t kRowBytes = 32;
/// Largest lattice step (as a difference to 256 box.lo) and radius step a reader takes.
constexpr std::int64_t kMaxLatticeSteps = std::int64_t{1} << 50;
// Grid kinds.
constexpr std::uint8_t kGridRows = 0;
constexpr std::uint8_t kGridList = 1;
// Polytope kinds.
constexpr std::uint8_t kFromShape = 0;
constexpr std::uint8_t kAsRows = 1;

struct Section {
  SectionKind kind = SectionKind::kOccupancy;
  Encoding encoding = Encoding::kStored;
  std::uint32_t items = 0;
  std::uint64_t offset = 0;
  std::uint64_t stored = 0;
  std::uint64_t decoded = 0;
  std::uint64_t checksum = 0;
};

const char* sectionName(SectionKind kind) {
  switch (kind) {
    case SectionKind::kOccupancy:
      return "occupancy";
    case SectionKind::kRegions:
      return "regions";
    case SectionKind::kEdges:
      return "edges";
    case SectionKind::kGrids:
      return "grids";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// Numbers on the map's lattices: a tag bit per value says whether it is stored as a lattice
// step (a varint) or as an f64.

/// The witness-lattice step of coordinate k of p when p's coordinate is exactly on it.
std::optional<std::int64_t> latticeStepOf(const VoxelFrame& frame, int k, double p) {
  const double steps = (p - frame.cornerM()[k]) / frame.resolutionM() * kWitnessStepsPerVoxel;
  // Far inside what the reader takes, also as a difference to 256 box.lo.
  if (!(std::abs(steps) < 0x1p48)) return std::nullopt;
  const std::int64_t q = latticeStep(frame, k, p);
  if (latticeCoordinate(frame, k, q) != p || (p == 0.0 && std::signbit(p))) return std::nullopt;
  return q;
}

std::optional<std::int64_t> radiusStepOf(const VoxelFrame& frame, double r) {
  const double steps = r / frame.resolutionM() * kRadiusStepsPerVoxel;
  if (!(steps >= 0.0 && steps < 0x1p48)) return std::nullopt;
  const std::int64_t q = radiusStep(frame, r);
  if (latticeRadius(frame, q) != r || (r == 0.0 && std::signbit(r))) return std::nullopt;
  return q;
}

/// A point and a radius: a tag byte (bit k: coordinate k is a lattice step from 256 lo_k; bit 3:
/// the radius is a radius step), then the three coordinates and the radius.
void writeBall(Writer& out, const VoxelFrame& frame, const Voxel& lo, const Vec3& p, double r) {
  // The reader refuses what is not finite: a roadmap that has it is a bug of its builder.
  VOXROAD_ASSERT(p.allFinite() && std::isfinite(r), "a witness or interior ball is not finite");
  const int lo_k[3] = {lo.x, lo.y, lo.z};
  std::optional<std::int64_t> q[3];
  std::uint8_t tags = 0;
  for (int k = 0; k < 3; ++k) {
    q[k] = latticeStepOf(frame, k, p[k]);
    if (q[k]) tags |= static_cast<std::uint8_t>(1 << k);
  }
  const std::optional<std::int64_t> qr = radiusStepOf(frame, r);
  if (qr) tags |= 8;
  out.u8(tags);
  for (int k = 0; k < 3; ++k) {
    if (q[k]) {
      out.svarint(*q[k] - static_cast<std::int64_t>(kWitnessStepsPerVoxel) * lo_k[k]);
    } else {
      out.f64(p[k]);
    }
  }
  if (qr) {
    out.varint(static_cast<std::uint64_t>(*qr));
  } else {
    out.f64(r);
  }
}

void readBall(Reader& in, const VoxelFrame& frame, const Voxel& lo, Vec3& p, double& r,
              const char* what) {
  const std::uint8_t tags = in.u8(what);
  if (tags > 15) in.fail(what, " has tag bits ", static_cast<int>(tags), " (only bits 0-3 exist)");
  const int lo_k[3] = {lo.x, lo.y, lo.z};
  for (int k = 0; k < 3; ++k) {
    if (tags & (1 << k)) {
      const std::int64_t d = in.svarint(what);
      if (d > kMaxLatticeSteps || d < -kMaxLatticeSteps) {
        in.fail(what, " lattice step out of range");
      }
      p[k] = latticeCoordinate(frame, k,
                               d + static_cast<std::int64_t>(kWitnessStepsPerVoxel) * lo_k[k]);
    } else {
      p[k] = in.f64(what);
    }
  }
  if (tags & 8) {
    r = latticeRadius(frame, static_cast<std::int64_t>(in.varintAtMost(kMaxLatticeSteps, what)));
  } else {
    r = in.f64(what);
  }
  if (r < 0.0) in.fail(what, " has a negative radius ", r);
}

// ---------------------------------------------------------------------------------------------
// Regions

/// True if the polytopes have the same rows (values).
bool sameRows(const HPolytope& a, const HPolytope& b) {
  return a.rows() == b.rows() && a.A() == b.A() && a.b() == b.b();
}

/// Which rows of `raw` make `p`, in order; nullopt when p is not such a subset.
std::optional<std::vector<bool>> subsetMask(const HPolytope& raw, const HPolytope& p) {
  std::vector<bool> keep(static_cast<std::size_t>(raw.rows()), false);
  int next = 0;
  for (int i = 0; i < raw.rows() && next < p.rows(); ++i) {
    if (raw.A().row(i) == p.A().row(next) && raw.b()[i] == p.b()[next]) {
      keep[static_cast<std::size_t>(i)] = true;
      ++next;
    }
  }
  if (next != p.rows()) return std::nullopt;
  return keep;
}

void writeRegion(Writer& out, std::size_t id, const Region& r, const VoxelFrame& frame) {
  const Voxel& lo = r.box.lo;
  const Voxel& hi = r.box.hi;
  out.varint(static_cast<std::uint64_t>(lo.x));
  out.varint(static_cast<std::uint64_t>(lo.y));
  out.varint(static_cast<std::uint64_t>(lo.z));
  out.varint(static_cast<std::uint64_t>(hi.x - lo.x));
  out.varint(static_cast<std::uint64_t>(hi.y - lo.y));
  out.varint(static_cast<std::uint64_t>(hi.z - lo.z));
  out.varint(static_cast<std::uint64_t>(r.seed.x - lo.x));
  out.varint(static_cast<std::uint64_t>(r.seed.y - lo.y));
  out.varint(static_cast<std::uint64_t>(r.seed.z - lo.z));
  const bool from_shape = r.shape && shapeProblem(*r.shape, r.box).empty() &&
                          sameRows(rawPolytopeOf(frame, r.box, *r.shape), r.polytope_raw);
  if (from_shape) {
    out.u8(kFromShape);
    std::uint64_t mask = 0;
    for (std::size_t e = 0; e < r.shape->chamfers.size(); ++e) {
      if (r.shape->chamfers[e].slope > 0) mask |= std::uint64_t{1} << e;
    }
    out.varint(mask);
    const int lo_k[3] = {lo.x, lo.y, lo.z};
    for (std::size_t e = 0; e < r.shape->chamfers.size(); ++e) {
      const RegionShape::Chamfer& c = r.shape->chamfers[e];
      if (c.slope == 0) continue;
      out.varint(static_cast<std::uint64_t>(c.slope));
      out.u8(static_cast<std::uint8_t>(c.steep | (c.creator << 1)));
      for (int k = 0; k < 2; ++k) {
        const int axis = chamferAxis(static_cast<int>(e), k);
        out.varint(static_cast<std::uint64_t>(c.anchor[static_cast<std::size_t>(k)] - lo_k[axis]));
      }
    }
  } else {
    out.u8(kAsRows);
    out.varint(static_cast<std::uint64_t>(r.polytope_raw.rows()));
    out.rows(r.polytope_raw);
  }
  const auto rows_ok = [](int rows) { return rows >= 4 && rows <= static_cast<int>(kMaxRows); };
  if (!rows_ok(r.polytope_raw.rows()) || !rows_ok(r.polytope.rows())) {
    throwInputError("region ", id, " has ", r.polytope_raw.rows(), " raw and ", r.polytope.rows(),
                    " rows; a file holds 4 to ", kMaxRows);
  }
  const std::optional<std::vector<bool>> mask = subsetMask(r.polytope_raw, r.polytope);
  if (mask) {
    out.u8(kFromShape);
    for (std::size_t byte = 0; byte < (mask->size() + 7) / 8; ++byte) {
      std::uint8_t bits = 0;
      for (std::size_t i = 0; i < 8 && 8 * byte + i < mask->size(); ++i)
        bits |= static_cast<std::uint8_t>((*mask)[8 * byte + i] ? 1 << i : 0);
      out.u8(bits);
    }
  } else {
    out.u8(kAsRows);
    out.varint(static_cast<std::uint64_t>(r.polytope.rows()));
    out.rows(r.polytope);
  }
  writeBall(out, frame, lo, r.interior_point_m, r.inscribed_radius_m);
}

Region readRegion(Reader& in, std::size_t id, const VoxelFrame& frame) {
  Region r;
  const Vec3i& dims = frame.dims();
  std::int64_t lo[3], extent[3], seed[3];
  for (int k = 0; k < 3; ++k)
    lo[k] = static_cast<std::int64_t>(in.varintAtMost(dims[k] - 1, "region box"));
  for (int k = 0; k < 3; ++k) {
    extent[k] = static_cast<std::int64_t>(in.varintAtMost(dims[k] - 1 - lo[k], "region box"));
  }
  for (int k = 0; k < 3; ++k)
    seed[k] = static_cast<std::int64_t>(in.varintAtMost(extent[k], "region seed"));
  r.box.lo = Voxel{static_cast<int>(lo[0]), static_cast<int>(lo[1]), static_cast<int>(lo[2])};
  r.box.hi = Voxel{static_cast<int>(lo[0] + extent[0]), static_cast<int>(lo[1] + extent[1]),
                   static_cast<int>(lo[2] + extent[2])};
  r.seed = Voxel{static_cast<int>(lo[0] + seed[0]), static_cast<int>(lo[1] + seed[1]),
                 static_cast<int>(lo[2] + seed[2])};
  const std::uint8_t raw_kind = in.u8("region polytope kind");
  if (raw_kind == kFromShape) {
    RegionShape shape;
    const std::uint64_t mask = in.varintAtMost((1 << shape.chamfers.size()) - 1, "chamfer mask");
    for (std::size_t e = 0; e < shape.chamfers.size(); ++e) {
      if (((mask >> e) & 1) == 0) continue;
      RegionShape::Chamfer& c = shape.chamfers[e];
      c.slope = static_cast<std::int32_t>(in.varintAtMost(1 << 20, "chamfer slope"));
      if (c.slope == 0) in.fail("region ", id, " chamfer ", e, " has slope 0");
      const std::uint8_t faces = in.u8("chamfer faces");
      if (faces > 3) in.fail("region ", id, " chamfer ", e, " has face bits ", int{faces});
      c.steep = faces & 1;
      c.creator = faces >> 1;
      for (int k = 0; k < 2; ++k) {
        const int axis = chamferAxis(static_cast<int>(e), k);
        c.anchor[static_cast<std::size_t>(k)] = static_cast<std::int32_t>(
            lo[axis] + static_cast<std::int64_t>(in.varintAtMost(extent[axis], "chamfer anchor")));
      }
    }
    const std::string problem = shapeProblem(shape, r.box);
    if (!problem.empty()) in.fail("region ", id, ": ", problem);
    r.polytope_raw = rawPolytopeOf(frame, r.box, shape);
    r.shape = shape;
  } else if (raw_kind == kAsRows) {
    const std::uint64_t rows = in.varint("region raw row count");
    if (rows < kMinRows || rows > kMaxRows) {
      in.fail("region ", id, " has ", rows, " raw rows; need ", kMinRows, " to ", kMaxRows);
    }
    in.need(rows * kRowBytes, "region raw rows");
    r.polytope_raw =
        file_codec::readRows(in, static_cast<std::uint32_t>(rows), "region raw polytope");
  } else {
    in.fail("region ", id, " has polytope kind ", int{raw_kind}, " (0 or 1)");
  }
  const std::uint8_t kind = in.u8("region polytope kind");
  if (kind == kFromShape) {
    const auto raw_rows = static_cast<std::size_t>(r.polytope_raw.rows());
    std::vector<bool> keep(raw_rows, false);
    for (std::size_t byte = 0; byte < (raw_rows + 7) / 8; ++byte) {
      const std::uint8_t bits = in.u8("region row mask");
      for (std::size_t i = 0; i < 8; ++i) {
        if (((bits >> i) & 1) == 0) continue;
        if (8 * byte + i >= raw_rows) in.fail("region ", id, " row mask names a row past the last");
        keep[8 * byte + i] = true;
      }
    }
    if (static_cast<std::uint64_t>(std::count(keep.begin(), keep.end(), true)) < kMinRows) {
      in.fail("region ", id, " keeps fewer than ", kMinRows, " rows");
    }
    r.polytope = r.polytope_raw.selectRows(keep);
  } else if (kind == kAsRows) {
    const std::uint64_t rows = in.varint("region row count");
    if (rows < kMinRows || rows > kMaxRows) {
      in.fail("region ", id, " has ", rows, " rows; need ", kMinRows, " to ", kMaxRows);
    }
    in.need(rows * kRowBytes, "region rows");
    r.polytope = file_codec::readRows(in, static_cast<std::uint32_t>(rows), "region polytope");
  } else {
    in.fail("region ", id, " has row kind ", int{kind}, " (0 or 1)");
  }
  readBall(in, frame, r.box.lo, r.interior_point_m, r.inscribed_radius_m, "region interior ball");
  return r;
}

// ---------------------------------------------------------------------------------------------
// Grids: per region, the x interval of every (y, z) row of its box, or the voxel list.

/// Per-row arrays of writeGrid, kept from one grid to the next.
struct GridRowScratch {
  std::vector<std::int64_t> first, last, count;
};

void writeGrid(Writer& out, std::size_t id, const Region& r, const VoxelFrame& frame,
               GridRowScratch& scratch) {
  const VoxelBox& box = r.box;
  const std::int64_t nx = box.hi.x - box.lo.x + 1;
  const std::int64_t ny = box.hi.y - box.lo.y + 1;
  const std::int64_t nz = box.hi.z - box.lo.z + 1;
  const auto rows = static_cast<std::size_t>(ny * nz);
  // Per row: first and last x (relative), and the voxel count.
  std::vector<std::int64_t>& first = scratch.first;
  std::vector<std::int64_t>& last = scratch.last;
  std::vector<std::int64_t>& count = scratch.count;
  first.assign(rows, nx);
  last.assign(rows, -1);
  count.assign(rows, 0);
  // Run by run, each split where it leaves a map row (only a box as wide as the map has such).
  r.voxels.forEachRowPart(frame.dims().x(), [&](std::uint32_t v, std::uint32_t part) {
    const Voxel at = frame.voxelOfIndex(v);
    const std::int64_t x0 = at.x - box.lo.x;
    const std::int64_t x1 = x0 + static_cast<std::int64_t>(part) - 1;
    const std::int64_t y = at.y - box.lo.y, z = at.z - box.lo.z;
    if (x0 < 0 || y < 0 || z < 0 || y >= ny || z >= nz || x0 >= nx) {
      throwInputError("region ", id, " has grid voxel ", v, " outside its box");
    }
    if (x1 >= nx) {
      throwInputError("region ", id, " has grid voxel ", v + static_cast<std::uint64_t>(nx - x0),
                      " outside its box");
    }
    const auto row = static_cast<std::size_t>(y + ny * z);
    first[row] = std::min(first[row], x0);
    last[row] = std::max(last[row], x1);
    count[row] += static_cast<std::int64_t>(part);
    return true;
  });
  bool intervals = true, whole = true;
  for (std::size_t row = 0; row < rows && intervals; ++row) {
    intervals = count[row] == 0 || count[row] == last[row] - first[row] + 1;
    whole = whole && count[row] == nx;
  }
  if (whole) {
    // Every row is the box's: each (a, b) below is (0, 0), as is its difference, one byte each.
    out.u8(kGridRows);
    out.zeros(2 * rows);
    return;
  }
  if (!intervals) {
    out.u8(kGridList);
    out.varint(r.voxels.size());
    std::uint32_t previous = 0;
    for (const std::uint32_t v : r.voxels) {
      out.varint(v - previous);
      previous = v;
    }
    return;
  }
  out.u8(kGridRows);
  // Row (a, b): a voxels missing at the low end, b at the high end; an empty row is (nx, 0).
  // Each is stored as its difference to the row one z below, else one y below.
  // a and b replace first and last in place: a row's first and last are read only for its own
  // a and b.
  std::vector<std::int64_t>& a = first;
  std::vector<std::int64_t>& b = last;
  for (std::size_t row = 0; row < rows; ++row) {
    a[row] = count[row] == 0 ? nx : first[row];
    b[row] = count[row] == 0 ? 0 : nx - 1 - last[row];
    const auto rowSigned = static_cast<std::int64_t>(row);
    const std::size_t below = rowSigned >= ny ? row - static_cast<std::size_t>(ny) : row - 1;
    const bool has_below = rowSigned >= ny || rowSigned % ny != 0;
    out.svarint(a[row] - (has_below ? a[below] : 0));
    out.svarint(b[row] - (has_below ? b[below] : 0));
  }
}

/// Reads region `id`'s grid into `voxels` (sorted), checking that it lies in the box, is free
/// and holds the seed.
void readGrid(Reader& in, std::size_t id, const Region& r, const VoxelFrame& frame,
              const std::vector<std::uint64_t>& occupancy, VoxelRuns& voxels) {
  voxels.clear();
  const VoxelBox& box = r.box;
  const std::size_t voxel_count = frame.voxelCount();
  const std::uint8_t kind = in.u8("grid kind");
  if (kind == kGridList) {
    const std::uint64_t count = in.varint("grid voxel count");
    if (count == 0 || count > in.remaining()) {
      in.fail("region ", id, " has ", count, " grid voxels in ", in.remaining(), " bytes");
    }
    std::uint64_t value = 0;
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::uint64_t delta = in.varint("grid voxels");
      if (i > 0 && delta == 0) in.fail("region ", id, " grid voxels are not strictly increasing");
      if (delta >= voxel_count || value + delta >= voxel_count) {
        in.fail("region ", id, " has a grid voxel outside the map");
      }
      value += delta;
      voxels.push_back(static_cast<std::uint32_t>(value));
      if (!box.contains(frame.voxelOfIndex(static_cast<std::size_t>(value))))
        in.fail("region ", id, " has a grid voxel outside its box");
    }
  } else if (kind == kGridRows) {
    const std::int64_t nx = box.hi.x - box.lo.x + 1;
    const std::int64_t ny = box.hi.y - box.lo.y + 1;
    const std::int64_t nz = box.hi.z - box.lo.z + 1;
    const auto rows = static_cast<std::size_t>(ny * nz);
    in.need(2 * rows, "grid rows");
    std::vector<std::int64_t> a(rows), b(rows);
    for (std::size_t row = 0; row < rows; ++row) {
      const auto rowSigned = static_cast<std::int64_t>(row);
      const std::size_t below = rowSigned >= ny ? row - static_cast<std::size_t>(ny) : row - 1;
      const bool has_below = rowSigned >= ny || rowSigned % ny != 0;
      const std::int64_t da = in.svarint("grid row");
      const std::int64_t db = in.svarint("grid row");
      if (da > nx || da < -nx || db > nx || db < -nx) {
        in.fail("region ", id, " has a grid row outside its box");
      }
      a[row] = da + (has_below ? a[below] : 0);
      b[row] = db + (has_below ? b[below] : 0);
      const bool empty = a[row] == nx && b[row] == 0;
      if (!empty && (a[row] < 0 || b[row] < 0 || a[row] + b[row] >= nx)) {
        in.fail("region ", id, " has a grid row outside its box");
      }
      if (empty) continue;
      const Voxel start{box.lo.x + static_cast<int>(a[row]),
                        box.lo.y + static_cast<int>(rowSigned % ny),
                        box.lo.z + static_cast<int>(rowSigned / ny)};
      voxels.appendRun(static_cast<std::uint32_t>(frame.linearIndex(start)),
                       static_cast<std::uint32_t>(nx - a[row] - b[row]));
    }
    if (voxels.empty()) in.fail("region ", id, " has an empty grid");
    // Rows are in (z, y) order, so the voxels come out sorted.
  } else {
    in.fail("region ", id, " has grid kind ", int{kind}, " (0 or 1)");
  }
  for (const VoxelRuns::Run& run : voxels.runs()) {
    const std::optional<std::uint64_t> v = firstSetBit(occupancy, run.first, run.end());
    if (v) in.fail("region ", id, " contains occupied voxel ", *v);
  }
  if (!voxels.contains(frame.linearIndex(r.seed))) {
    in.fail("region ", id, " does not contain its seed voxel");
  }
  voxels.shrink_to_fit();
}

/// Steps over region `id`'s grid without decoding it (readGrid checks it when it is read).
void skipGrid(Reader& in, std::size_t id, const Region& r) {
  const std::uint8_t kind = in.u8("grid kind");
  std::uint64_t values = 0;
  if (kind == kGridList) {
    values = in.varint("grid voxel count");
  } else if (kind == kGridRows) {
    values = 2 * static_cast<std::uint64_t>(r.box.hi.y - r.box.lo.y + 1) *
             static_cast<std::uint64_t>(r.box.hi.z - r.box.lo.z + 1);
  } else {
    in.fail("region ", id, " has grid kind ", int{kind}, " (0 or 1)");
  }
  if (values > in.remaining()) in.fail("truncated: region ", id, " grid");
  for (std::uint64_t i = 0; i < values; ++i)
    (void)in.varint("grid");
}

// ---------------------------------------------------------------------------------------------
// Edges: endpoints as differences, witness balls on the lattice.

/// Edges [begin, end) of the section (each coded against the edge before it).
void writeEdges(Writer& out, const std::vector<RegionEdgeRecord>& edges, std::size_t begin,
                std::size_t end, const std::vector<Region>& regions, const VoxelFrame& frame) {
  std::uint32_t prev_u = begin > 0 ? edges[begin - 1].u : 0;
  std::uint32_t prev_v = begin > 0 ? edges[begin - 1].v : 0;
  for (std::size_t i = begin; i < end; ++i) {
    const RegionEdgeRecord& e = edges[i];
    out.varint(e.u - prev_u);
    out.varint(i > 0 && e.u == prev_u ? e.v - prev_v : e.v - e.u);
    writeBall(out, frame, regions[e.u].box.lo, e.edge.witness_m, e.edge.overlap_radius_m);
    prev_u = e.u;
    prev_v = e.v;
  }
}

// `contacts`: whether the recorded graph options allow contact edges (radius 0); true when
// the options are not recorded.
std::vector<RegionEdgeRecord> readEdges(Reader& in, std::size_t count,
                                        const std::vector<Region>& regions, const VoxelFrame& frame,
                                        bool contacts) {
  std::vector<RegionEdgeRecord> edges;
  edges.reserve(count);
  const std::uint64_t n = regions.size();
  std::uint64_t u = 0, v = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint64_t du = in.varintAtMost(n, "edge endpoint");
    const std::uint64_t dv = in.varintAtMost(n, "edge endpoint");
    if (du == 0 && i > 0) {
      v += dv;
    } else {
      u += du;
      v = u + dv;
    }
    if (dv == 0 || u >= n || v >= n) {
      in.fail("edge ", i, " has endpoints (", u, ", ", v, "); need u < v < region count ", n);
    }
    RegionEdgeRecord& e = edges.emplace_back();
    e.u = static_cast<std::uint32_t>(u);
    e.v = static_cast<std::uint32_t>(v);
    readBall(in, frame, regions[e.u].box.lo, e.edge.witness_m, e.edge.overlap_radius_m,
             "edge witness");
    if (!contacts && e.edge.isContact()) {
      in.fail("edge ", i, " is a contact edge (radius 0), but the graph has none");
    }
    e.edge.length_m = (regions[e.u].interior_point_m - regions[e.v].interior_point_m).norm();
    if (!std::isfinite(e.edge.length_m)) in.fail("edge ", i, " has a length that is not finite");
  }
  return edges;
}

// ---------------------------------------------------------------------------------------------
// Sections

Bytes deflateBytes(const Bytes& raw) {
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  Bytes out(static_cast<std::size_t>(size));
  const int status = compress2(out.data(), &size, raw.data(), static_cast<uLong>(raw.size()), 6);
  VOXROAD_ASSERT(status == Z_OK, "deflate failed");
  out.resize(static_cast<std::size_t>(size));
  return out;
}

/// A section's raw bytes, before the choice of its encoding.
struct RawSection {
  SectionKind kind;
  std::size_t items;
  Bytes raw;
};

/// The sections of a file as stored, in file order: each deflated when that makes it smaller.
/// Sections are queued raw and packed in batches on up to `threads` threads, the largest first
/// (each on its own, so the bytes do not depend on the number); a batch's raw bytes are freed
/// once packed, so that only the queued ones are held raw.
class SectionBodies {
 public:
  explicit SectionBodies(int threads) : threads_(std::max(1, threads)) {}

  void add(RawSection raw) {
    VOXROAD_ASSERT(raw.items <= UINT32_MAX, "too many items in a section");
    pending_bytes_ += raw.raw.size();
    pending_.push_back(std::move(raw));
  }

  /// Deflates the queued sections once their raw bytes reach `bytes`: batches large enough
  /// that the threads' shares even out (the edge section alone is 15 MB on the nav2 warehouse).
  void packFrom(std::size_t bytes) {
    if (pending_bytes_ >= bytes) pack();
  }

  /// Deflates the queued sections.
  void pack() {
    const std::size_t first = sections_.size(), count = pending_.size();
    std::vector<std::size_t> order(count);
    for (std::size_t i = 0; i < count; ++i)
      order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return pending_[x].raw.size() > pending_[y].raw.size();
    });
    sections_.resize(first + count);
    bodies_.resize(first + count);
    runEach(threads_, count, [&](std::size_t k) {
      const std::size_t i = order[k];
      RawSection& raw = pending_[i];
      Section& s = sections_[first + i];
      Bytes& body = bodies_[first + i];
      s.kind = raw.kind;
      s.items = static_cast<std::uint32_t>(raw.items);
      s.decoded = raw.raw.size();
      Bytes packed = deflateBytes(raw.raw);
      if (packed.size() < raw.raw.size()) {
        s.encoding = Encoding::kDeflate;
        body = std::move(packed);
      } else {
        body = std::move(raw.raw);
      }
      Bytes().swap(raw.raw);
      s.stored = body.size();
      s.checksum = file_codec::fnv1a64(body.data(), body.size());
    });
    pending_.clear();
    pending_bytes_ = 0;
  }

  /// The header, the table and the sections.
  Bytes finish(const Roadmap& roadmap) {
    pack();
    Writer out;
    file_codec::writeHeader(out, roadmap, kRoadmapFormatVersion);
    out.u32(static_cast<std::uint32_t>(sections_.size()));
    std::uint64_t offset = out.size() + kSectionEntryBytes * sections_.size() + kChecksumBytes;
    std::uint64_t total = offset;
    for (Section& s : sections_) {
      s.offset = offset;
      offset += s.stored;
      total += s.stored;
      out.u8(static_cast<std::uint8_t>(s.kind));
      out.u8(static_cast<std::uint8_t>(s.encoding));
      out.u16(0);
      out.u32(s.items);
      out.u64(s.offset);
      out.u64(s.stored);
      out.u64(s.decoded);
      out.u64(s.checksum);
    }
    out.u64(file_codec::fnv1a64(out.bytes().data(), out.size()));
    out.reserveMore(static_cast<std::size_t>(total - out.size()));
    for (Bytes& body : bodies_) {
      out.append(body.data(), body.size());
      Bytes().swap(body);
    }
    return std::move(out.bytes());
  }

 private:
  int threads_;
  std::vector<RawSection> pending_;
  std::size_t pending_bytes_ = 0;
  std::vector<Section> sections_;
  std::vector<Bytes> bodies_;
};

/// A roadmap file opened for reading ranges of it; a stream that cannot seek (a pipe) is read
/// whole at once.
class FileSource {
 public:
  explicit FileSource(const std::string& path) : path_(path), file_(path, std::ios::binary) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {
      throwFileError(path, EISDIR, "roadmap file '", path, "': is a folder, not a roadmap file");
    }
    if (!file_) {
      throwFileError(path, errno != 0 ? errno : ENOENT, "roadmap file '", path,
                     "': cannot open for reading");
    }
    std::streamoff size = -1;
    if (file_.seekg(0, std::ios::end)) size = file_.tellg();
    if (size >= 0 && file_.seekg(0, std::ios::beg)) {
      size_ = static_cast<std::uint64_t>(size);
    } else {
      file_.clear();
      Bytes all;
      all.assign(std::istreambuf_iterator<char>(file_), std::istreambuf_iterator<char>());
      if (file_.bad()) throwInputError("roadmap file '", path, "': read error");
      size_ = all.size();
      all_ = std::move(all);
    }
  }

  std::uint64_t size() const { return size_; }

  /// Bytes [offset, offset + n), which the caller checked lie in the file.
  Bytes read(std::uint64_t offset, std::uint64_t n) {
    VOXROAD_ASSERT(offset <= size_ && n <= size_ - offset, "read past the end of the file");
    if (all_) {
      return Bytes(all_->begin() + static_cast<std::ptrdiff_t>(offset),
                   all_->begin() + static_cast<std::ptrdiff_t>(offset + n));
    }
    Bytes out(static_cast<std::size_t>(n));
    file_.seekg(static_cast<std::streamoff>(offset));
    file_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n));
    if (!file_ || static_cast<std::uint64_t>(file_.gcount()) != n) {
      throwInputError("roadmap file '", path_, "': read error");
    }
    return out;
  }

  /// The whole file.
  Bytes readAll() { return all_ ? std::move(*all_) : read(0, size_); }

  /// Bytes [offset, offset + n) of the header, or an error saying the file is too short for it.
  Bytes readHeaderPart(std::uint64_t offset, std::uint64_t n) {
    if (size_ < offset || size_ - offset < n) {
      throwInputError("roadmap file '", path_, "': truncated: ", size_,
                      " bytes, too short for the header");
    }
    return read(offset, n);
  }

 private:
  const std::string& path_;
  std::ifstream file_;
  std::uint64_t size_ = 0;
  std::optional<Bytes> all_;
};

/// The bytes of a version 5-6 header, up to and including its checksum.
Bytes readHeaderBytes(FileSource& src, std::uint32_t version) {
  std::uint64_t at = file_codec::kHeaderFixedBytes;
  const auto u32At = [&](std::uint64_t offset) {
    const Bytes b = src.readHeaderPart(offset, 4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(b[static_cast<std::size_t>(i)]) << (8 * i);
    return v;
  };
  for (int s = 0; s < 3; ++s)
    at += 4 + static_cast<std::uint64_t>(u32At(at));
  at += version >= 6 ? file_codec::kHeaderTailBytesV6 : file_codec::kHeaderTailBytesV5;
  const std::uint64_t sections = u32At(at);
  at += 4 + kSectionEntryBytes * sections + kChecksumBytes;
  return src.readHeaderPart(0, at);
}

std::vector<Section> readSectionTable(Reader& in, std::uint64_t file_size,
                                      std::uint64_t header_size) {
  const std::uint32_t count = in.u32("section count");
  std::vector<Section> sections(count);
  std::uint64_t offset = header_size;
  for (std::uint32_t i = 0; i < count; ++i) {
    Section& s = sections[i];
    const std::uint8_t kind = in.u8("section kind");
    const SectionKind expected = i < 3 ? static_cast<SectionKind>(i + 1) : SectionKind::kGrids;
    if (kind != static_cast<std::uint8_t>(expected)) {
      in.fail("section ", i, " has kind ", int{kind}, ", expected ", static_cast<int>(expected),
              " (", sectionName(expected), ")");
    }
    s.kind = expected;
    const std::uint8_t encoding = in.u8("section encoding");
    if (encoding > 1) in.fail("section ", i, " has encoding ", int{encoding}, " (0 or 1)");
    s.encoding = static_cast<Encoding>(encoding);
    if (in.u16("reserved section bytes") != 0) in.fail("reserved section bytes must be 0");
    s.items = in.u32("section item count");
    s.offset = in.u64("section offset");
    s.stored = in.u64("section length");
    s.decoded = in.u64("section decoded length");
    s.checksum = in.u64("section checksum");
    if (s.offset != offset) {
      in.fail("section ", i, " (", sectionName(s.kind), ") starts at ", s.offset, ", expected ",
              offset, " (sections follow each other)");
    }
    if (s.stored > file_size - offset) {
      in.fail("truncated: section ", i, " (", sectionName(s.kind), ") needs ", s.stored,
              " bytes but the file has ", file_size - offset, " after its start");
    }
    if (s.encoding == Encoding::kStored ? s.decoded != s.stored
                                        : s.decoded > kMaxInflateRatio * s.stored + 64) {
      in.fail("section ", i, " (", sectionName(s.kind), ") claims ", s.decoded,
              " decoded bytes from ", s.stored);
    }
    offset += s.stored;
  }
  if (count < 3) in.fail("the file has ", count, " sections, at least 3 are needed");
  if (offset != file_size) {
    in.fail(file_size - offset, " unexpected bytes after the last section");
  }
  return sections;
}

/// A section's bytes as stored, checksummed.
Bytes storedBytes(FileSource& src, const std::string& path, const Section& s) {
  Bytes stored = src.read(s.offset, s.stored);
  if (file_codec::fnv1a64(stored.data(), stored.size()) != s.checksum) {
    throwInputError("roadmap file '", path, "': checksum mismatch in the ", sectionName(s.kind),
                    " section at byte offset ", s.offset, " (file corrupted)");
  }
  return stored;
}

/// Decoded lengths up to this, or up to kOneCallRatio times the stored bytes, are inflated by
/// libdeflate in one call into a buffer of that length; longer claims by zlib, whose buffer
/// grows as the output arrives. So a length the data does not back allocates at most
/// max(16 MiB, 8 x the stored bytes, which are in memory already) before it is refused. The
/// sections of the shared maps stay within both bounds (grid blocks close at 256 KiB; the
/// warehouse's edges deflate 6.4 to 1).
constexpr std::uint64_t kOneCallBytes = std::uint64_t{16} << 20;
constexpr std::uint64_t kOneCallRatio = 8;

[[noreturn]] void failInflate(const std::string& path, SectionKind kind, std::uint64_t offset,
                              std::uint64_t decoded, const std::string& why) {
  throwInputError("roadmap file '", path, "': the ", sectionName(kind), " section at byte offset ",
                  offset, " does not inflate to its ", decoded, " bytes (", why, ")");
}

// libdeflate: about half of zlib's instructions for the same stream (docs/roadmap-format.md,
// "Section table").
Bytes inflateInOneCall(const std::string& path, SectionKind kind, std::uint64_t offset,
                       const std::uint8_t* stored, std::size_t stored_size, std::uint64_t decoded) {
  const std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> d(
      libdeflate_alloc_decompressor(), &libdeflate_free_decompressor);
  if (!d) throw std::bad_alloc();
  Bytes out(static_cast<std::size_t>(decoded));
  std::size_t used = 0;
  switch (libdeflate_zlib_decompress_ex(d.get(), stored, stored_size, out.data(), out.size(), &used,
                                        nullptr)) {
    case LIBDEFLATE_SUCCESS:
      if (used != stored_size) {
        failInflate(path, kind, offset, decoded,
                    "the stream ends " + std::to_string(stored_size - used) +
                        " bytes before its stored bytes");
      }
      return out;
    case LIBDEFLATE_SHORT_OUTPUT:
      failInflate(path, kind, offset, decoded, "the stream ends early");
    case LIBDEFLATE_INSUFFICIENT_SPACE:
      failInflate(path, kind, offset, decoded, "the stream holds more");
    default:
      failInflate(path, kind, offset, decoded, "the stream is not valid zlib data");
  }
}

// zlib, the buffer grown as the output arrives.
Bytes inflateGrowing(const std::string& path, SectionKind kind, std::uint64_t offset,
                     const std::uint8_t* stored, std::size_t stored_size, std::uint64_t decoded) {
  const auto fail = [&](int status) {
    failInflate(path, kind, offset, decoded, "zlib status " + std::to_string(status));
  };
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) fail(Z_MEM_ERROR);
  zs.next_in = const_cast<Bytef*>(stored);
  zs.avail_in = static_cast<uInt>(stored_size);
  constexpr std::uint64_t kFirstChunk = 1 << 16;
  Bytes out;
  int status = Z_OK;
  while (status == Z_OK) {
    const std::uint64_t have = out.size();
    if (have == decoded) {
      // Everything claimed is in: the stream must end here.
      std::uint8_t probe = 0;
      zs.next_out = &probe;
      zs.avail_out = 1;
      status = inflate(&zs, Z_NO_FLUSH);
      if (status == Z_STREAM_END && zs.avail_out == 1) break;
      inflateEnd(&zs);
      fail(status == Z_STREAM_END ? Z_DATA_ERROR : status);
    }
    const std::uint64_t grown = std::min(decoded, std::max(kFirstChunk, 2 * have));
    out.resize(static_cast<std::size_t>(grown));
    zs.next_out = out.data() + have;
    zs.avail_out = static_cast<uInt>(std::min<std::uint64_t>(grown - have, UINT32_MAX));
    status = inflate(&zs, Z_NO_FLUSH);
    out.resize(static_cast<std::size_t>(zs.total_out));
    if (status == Z_BUF_ERROR && zs.avail_in == 0) break;  // the data ended early
  }
  const std::size_t left = zs.avail_in;
  inflateEnd(&zs);
  if (status != Z_STREAM_END || out.size() != decoded) fail(status);
  if (left != 0) {
    failInflate(path, kind, offset, decoded,
                "the stream ends " + std::to_string(left) + " bytes before its stored bytes");
  }
  return out;
}

/// Inflates the stored bytes of section `kind` at `offset` to exactly `decoded` bytes (the
/// section table has bounded `decoded` by what deflate can expand the stored bytes to).
Bytes inflateBytes(const std::string& path, SectionKind kind, std::uint64_t offset,
                   const std::uint8_t* stored, std::size_t stored_size, std::uint64_t decoded) {
  VOXROAD_ASSERT(decoded <= kMaxInflateRatio * stored_size + 64,
                 "the section table bounds a section's decoded size");
  if (decoded <= kOneCallBytes || decoded / kOneCallRatio <= stored_size) {
    return inflateInOneCall(path, kind, offset, stored, stored_size, decoded);
  }
  return inflateGrowing(path, kind, offset, stored, stored_size, decoded);
}

/// A section's bytes, checksummed and decoded.
Bytes sectionBytes(FileSource& src, const std::string& path, const Section& s) {
  Bytes stored = storedBytes(src, path, s);
  if (s.encoding == Encoding::kStored) return stored;
  return inflateBytes(path, s.kind, s.offset, stored.data(), stored.size(), s.decoded);
}

// The content of a file of version 5 or 6 (6 adds the build record to the header); without
// options.keep_voxels, the grid blocks as stored go to `kept`.
RoadmapContent decodeSectioned(const std::string& path, FileSource& src, std::uint32_t version,
                               const RoadmapLoadOptions& options,
                               std::vector<detail::LazyGrids::Block>& kept) {
  const Bytes header = readHeaderBytes(src, version);
  Reader in(path, header.data(), header.size() - kChecksumBytes);
  in.skip(file_codec::kPrefixBytes);
  RoadmapContent rm;
  file_codec::readHeader(in, version, rm);
  const std::vector<Section> sections = readSectionTable(in, src.size(), header.size());
  if (in.remaining() != 0) in.fail(in.remaining(), " unexpected bytes before the header checksum");
  std::uint64_t stored = 0;
  for (int i = 0; i < 8; ++i)
    stored |= static_cast<std::uint64_t>(header[header.size() - kChecksumBytes + i]) << (8 * i);
  if (stored != file_codec::fnv1a64(header.data(), header.size() - kChecksumBytes)) {
    throwInputError("roadmap file '", path, "': checksum mismatch in the header (file corrupted)");
  }
  const VoxelFrame& frame = rm.map.frame;

  {
    const Section& s = sections[0];
    const Bytes bytes = sectionBytes(src, path, s);
    Reader occupancy(path, bytes.data(), bytes.size(), 0, "occupancy");
    if (s.items != 0) occupancy.fail("the occupancy section has item count ", s.items, ", not 0");
    file_codec::readOccupancyRuns(occupancy, bytes.size(), rm);
  }
  if (options.after_occupancy) options.after_occupancy(rm.map, rm.occupancy_bits);
  {
    const Section& s = sections[1];
    const Bytes bytes = sectionBytes(src, path, s);
    Reader regions(path, bytes.data(), bytes.size(), 0, "regions");
    if (s.items > bytes.size() / kMinRegionBytes) {
      regions.fail("region count ", s.items, " does not fit the section's ", bytes.size(),
                   " bytes");
    }
    rm.regions.reserve(s.items);
    for (std::size_t id = 0; id < s.items; ++id)
      rm.regions.push_back(readRegion(regions, id, frame));
    if (regions.remaining() != 0) regions.fail(regions.remaining(), " bytes after the last region");
    if (rm.bridge_regions && *rm.bridge_regions > rm.regions.size()) {
      regions.fail("the header records ", *rm.bridge_regions, " bridge regions of ",
                   rm.regions.size(), " regions");
    }
  }
  {
    const Section& s = sections[2];
    const Bytes bytes = sectionBytes(src, path, s);
    Reader edges(path, bytes.data(), bytes.size(), 0, "edges");
    if (s.items > bytes.size() / kMinEdgeBytes) {
      edges.fail("edge count ", s.items, " does not fit the section's ", bytes.size(), " bytes");
    }
    rm.edges = readEdges(edges, s.items, rm.regions, frame, !rm.graph || rm.graph->contact_edges);
    if (edges.remaining() != 0) edges.fail(edges.remaining(), " bytes after the last edge");
  }
  std::size_t next = 0;
  for (std::size_t i = 3; i < sections.size(); ++i) {
    const Section& s = sections[i];
    if (s.items == 0 || s.items > rm.regions.size() - next) {
      throwInputError("roadmap file '", path, "': grid block ", i - 3, " holds ", s.items,
                      " grids; ", rm.regions.size() - next, " regions are left");
    }
    if (!options.keep_voxels) {
      // Checked but kept as stored, to be decoded region by region when a query asks.
      const Bytes stored = storedBytes(src, path, s);
      detail::LazyGrids::Block block;
      block.first_region = next;
      block.regions = s.items;
      block.deflated = s.encoding == Encoding::kDeflate;
      block.decoded_bytes = s.decoded;
      block.file_offset = s.offset;
      block.stored.assign(stored.begin(), stored.end());
      kept.push_back(std::move(block));
      next += s.items;
      continue;
    }
    const Bytes bytes = sectionBytes(src, path, s);
    Reader grids(path, bytes.data(), bytes.size(), 0, "grids");
    if (s.items > bytes.size() / kMinGridBytes) {
      grids.fail("grid count ", s.items, " does not fit the section's ", bytes.size(), " bytes");
    }
    for (std::size_t k = 0; k < s.items; ++k, ++next) {
      Region& region = rm.regions[next];
      readGrid(grids, next, region, frame, rm.occupancy_bits, region.voxels);
    }
    if (grids.remaining() != 0) grids.fail(grids.remaining(), " bytes after the last grid");
  }
  if (next != rm.regions.size()) {
    throwInputError("roadmap file '", path, "': the grid blocks hold ", next, " grids for ",
                    rm.regions.size(), " regions");
  }
  return rm;
}

Roadmap loadSectioned(const std::string& path, FileSource& src, std::uint32_t version,
                      const RoadmapLoadOptions& options) {
  std::vector<detail::LazyGrids::Block> kept;
  RoadmapContent rm = decodeSectioned(path, src, version, options, kept);
  std::optional<Roadmap> roadmap;
  try {
    roadmap.emplace(std::move(rm));
  } catch (const InputError& e) {
    throwInputError("roadmap file '", path, "': ", e.what());
  }
  if (!options.keep_voxels && !roadmap->hasGrids()) {
    detail::RoadmapAccess::keepGridBlocks(
        *roadmap, std::make_shared<const detail::LazyGrids>(path, std::move(kept)));
  }
  return std::move(*roadmap);
}

}  // namespace

namespace detail {

std::vector<int> LazyGrids::holding(const Roadmap& roadmap, const std::vector<int>& candidates,
                                    std::size_t linear) const {
  std::vector<int> ids;
  VoxelRuns voxels;
  for (std::size_t i = 0; i < candidates.size();) {
    // The candidates (ascending) of one block, decoded in one pass over it.
    const auto id = static_cast<std::size_t>(candidates[i]);
    const auto it =
        std::upper_bound(blocks_.begin(), blocks_.end(), id,
                         [](std::size_t r, const Block& b) { return r < b.first_region; });
    VOXROAD_ASSERT(it != blocks_.begin(), "no grid block holds the region");
    const Block& block = *(it - 1);
    Bytes inflated;
    const std::uint8_t* data = block.stored.data();
    std::size_t size = block.stored.size();
    if (block.deflated) {
      inflated = inflateBytes(path_, SectionKind::kGrids, block.file_offset, data, size,
                              block.decoded_bytes);
      data = inflated.data();
      size = inflated.size();
    }
    Reader in(path_, data, size, 0, "grids");
    std::size_t r = block.first_region;
    for (; i < candidates.size() &&
           static_cast<std::size_t>(candidates[i]) < block.first_region + block.regions;
         ++i) {
      const auto want = static_cast<std::size_t>(candidates[i]);
      for (; r < want; ++r)
        skipGrid(in, r, roadmap.regions()[r]);
      readGrid(in, r, roadmap.regions()[r], roadmap.frame(), roadmap.occupancyBits(), voxels);
      ++r;
      if (voxels.contains(linear)) ids.push_back(candidates[i]);
    }
  }
  return ids;
}

}  // namespace detail

namespace {

/// Consecutive items of a section (regions, edges or grids), encoded one after the other, with
/// where each grid ends.
struct SectionChunk {
  Bytes bytes;
  std::vector<std::size_t> grid_ends;
};
constexpr std::size_t kRegionChunkItems = 1024;
constexpr std::size_t kEdgeChunkItems = 16384;
/// Raw section bytes the writer queues before it deflates them.
constexpr std::size_t kRawBytesInFlight = std::size_t{64} << 20;

/// The chunks of `items` items, `per_chunk` each (the last one fewer).
std::size_t chunksOf(std::size_t items, std::size_t per_chunk) {
  return (items + per_chunk - 1) / per_chunk;
}

/// The bytes of `chunks`, one after the other; each chunk's are freed once copied.
Bytes joined(std::vector<SectionChunk>::iterator first, std::vector<SectionChunk>::iterator last) {
  std::size_t size = 0;
  for (auto it = first; it != last; ++it)
    size += it->bytes.size();
  Writer out;
  out.reserveMore(size);
  for (auto it = first; it != last; ++it) {
    out.append(it->bytes.data(), it->bytes.size());
    Bytes().swap(it->bytes);
  }
  return std::move(out.bytes());
}

/// Rethrows the first of `failures` (in file order), if any.
void rethrowFirst(const std::vector<std::exception_ptr>& failures) {
  for (const std::exception_ptr& failure : failures) {
    if (failure) std::rethrow_exception(failure);
  }
}

/// The sections of `roadmap`, into `bodies`, made on up to `threads` threads in chunks of regions
/// and edges; the grids in waves of chunks, each wave cut into blocks in order, the queued
/// sections packed once they hold kRawBytesInFlight (so that the raw bytes in memory are
/// bounded by that and a wave's).
/// @throws InputError naming the region a file cannot hold (the first such error in file order,
/// whatever the number of threads).
void encodeSections(const Roadmap& roadmap, int threads, SectionBodies& bodies) {
  const VoxelFrame& frame = roadmap.frame();
  const std::vector<Region>& regions = roadmap.regions();
  const auto range = [](std::size_t k, std::size_t per_chunk, std::size_t items) {
    return std::make_pair(k * per_chunk, std::min(items, (k + 1) * per_chunk));
  };
  {
    const std::vector<RegionEdgeRecord> edges = roadmap.edges();
    // Jobs: the occupancy, then the chunks of the regions and of the edges.
    const std::size_t first_edges = 1 + chunksOf(regions.size(), kRegionChunkItems);
    std::vector<SectionChunk> chunks(first_edges + chunksOf(edges.size(), kEdgeChunkItems));
    std::vector<std::exception_ptr> failures(chunks.size());
    runEach(threads, chunks.size(), [&](std::size_t job) {
      try {
        Writer out;
        if (job == 0) {
          file_codec::writeOccupancyRuns(out, roadmap);
        } else if (job < first_edges) {
          const auto [begin, end] = range(job - 1, kRegionChunkItems, regions.size());
          for (std::size_t id = begin; id < end; ++id)
            writeRegion(out, id, regions[id], frame);
        } else {
          const auto [begin, end] = range(job - first_edges, kEdgeChunkItems, edges.size());
          writeEdges(out, edges, begin, end, regions, frame);
        }
        chunks[job].bytes = std::move(out.bytes());
      } catch (const InputError&) {
        failures[job] = std::current_exception();
      }
    });
    rethrowFirst(failures);
    const auto at = [&](std::size_t k) { return chunks.begin() + static_cast<std::ptrdiff_t>(k); };
    bodies.add({SectionKind::kOccupancy, 0, std::move(chunks[0].bytes)});
    bodies.add({SectionKind::kRegions, regions.size(), joined(at(1), at(first_edges))});
    bodies.add({SectionKind::kEdges, edges.size(), joined(at(first_edges), chunks.end())});
  }
  const std::size_t grid_chunks = chunksOf(regions.size(), kRegionChunkItems);
  const std::size_t wave = 4 * static_cast<std::size_t>(std::max(1, threads));
  Writer block;
  std::size_t in_block = 0;
  for (std::size_t first = 0; first < grid_chunks; first += wave) {
    std::vector<SectionChunk> chunks(std::min(wave, grid_chunks - first));
    std::vector<std::exception_ptr> failures(chunks.size());
    runEach(threads, chunks.size(), [&](std::size_t k) {
      try {
        Writer out;
        GridRowScratch scratch;
        const auto [begin, end] = range(first + k, kRegionChunkItems, regions.size());
        for (std::size_t id = begin; id < end; ++id) {
          writeGrid(out, id, regions[id], frame, scratch);
          chunks[k].grid_ends.push_back(out.size());
        }
        chunks[k].bytes = std::move(out.bytes());
      } catch (const InputError&) {
        failures[k] = std::current_exception();
      }
    });
    rethrowFirst(failures);
    for (SectionChunk& chunk : chunks) {
      std::size_t from = 0;
      for (const std::size_t end : chunk.grid_ends) {
        block.append(chunk.bytes.data() + from, end - from);
        from = end;
        if (++in_block == kGridBlockRegions || block.size() >= kGridBlockBytes) {
          bodies.add({SectionKind::kGrids, in_block, std::move(block.bytes())});
          block = Writer();
          in_block = 0;
        }
      }
      Bytes().swap(chunk.bytes);
    }
    bodies.packFrom(kRawBytesInFlight);
  }
  if (in_block > 0) bodies.add({SectionKind::kGrids, in_block, std::move(block.bytes())});
}

}  // namespace

void saveRoadmap(const Roadmap& roadmap, const std::string& path, int threads) {
  if (threads < 0) {
    throwInputError("saveRoadmap: threads must be >= 0 (0: every hardware thread), got ", threads);
  }
  const VoxelFrame& frame = roadmap.frame();
  VOXROAD_ASSERT(roadmap.occupancyBits().size() == (frame.voxelCount() + 63) / 64,
                 "occupancy bits do not match the map size");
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
  SectionBodies bodies(resolveThreads(threads));
  try {
    encodeSections(roadmap, resolveThreads(threads), bodies);
  } catch (const InputError& e) {
    throwInputError("roadmap file '", path, "': ", e.what());
  }
  const Bytes bytes = bodies.finish(roadmap);
  detail::writeFileAtomically(path, "roadmap file", bytes.data(), bytes.size());
}

namespace {

/// The file's version, after its magic (InputError for a wrong magic or a newer version).
std::uint32_t readVersion(const std::string& path, FileSource& src) {
  const std::uint64_t size = src.size();
  if (size < sizeof file_codec::kMagic ||
      std::memcmp(src.read(0, sizeof file_codec::kMagic).data(), file_codec::kMagic,
                  sizeof file_codec::kMagic) != 0) {
    throwInputError("roadmap file '", path,
                    "': wrong magic, not a voxroad roadmap (expected \"VXRDMAP\\0\")");
  }
  const Bytes prefix = src.readHeaderPart(0, file_codec::kPrefixBytes);
  std::uint32_t version = 0;
  for (int i = 0; i < 4; ++i)
    version |= static_cast<std::uint32_t>(prefix[sizeof file_codec::kMagic + i]) << (8 * i);
  if (version > kRoadmapFormatVersion) {
    throwInputError("roadmap file '", path, "': newer version ", version,
                    ", this build reads up to ", kRoadmapFormatVersion);
  }
  if (version == 0) throwInputError("roadmap file '", path, "': invalid version 0");
  return version;
}

}  // namespace

std::uint32_t roadmapFileVersion(const std::string& path) {
  FileSource src(path);
  return readVersion(path, src);
}

RoadmapContent loadRoadmapContent(const std::string& path, std::uint32_t* version_out) {
  FileSource src(path);
  const std::uint32_t version = readVersion(path, src);
  if (version_out) *version_out = version;
  if (version < 5) return file_v4::decode(path, src.readAll(), version, {}).content();
  std::vector<detail::LazyGrids::Block> kept;
  RoadmapContent rm = decodeSectioned(path, src, version, {}, kept);
  try {
    Roadmap::checkContent(rm);
  } catch (const InputError& e) {
    throwInputError("roadmap file '", path, "': ", e.what());
  }
  return rm;
}

Roadmap loadRoadmap(const std::string& path, std::uint32_t* version_out,
                    const RoadmapLoadOptions& options) {
  FileSource src(path);
  const std::uint32_t version = readVersion(path, src);
  Roadmap roadmap = version < 5 ? file_v4::decode(path, src.readAll(), version, options)
                                : loadSectioned(path, src, version, options);
  if (version_out) *version_out = version;
  return roadmap;
}

}  // namespace voxroad
