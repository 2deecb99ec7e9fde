#include "voxroad/roadmap/build_roadmap.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "graph/region_edges.hpp"
#include "internal/bit_array.hpp"
#include "internal/disjoint_sets.hpp"
#include "internal/free_heap.hpp"
#include "internal/huge_page_allocator.hpp"
#include "internal/run_on_threads.hpp"
#include "roadmap/roadmap_access.hpp"
#include "voxroad/error.hpp"
#include "voxroad/grid/distance_transform.hpp"
#include "voxroad/grid/free_components.hpp"
#include "voxroad/grid/robot_body.hpp"
#include "voxroad/version.hpp"

namespace voxroad {

namespace {

// Morton (Z-order) code of a voxel-box centre: x, y, z bits interleaved (21 bits each, enough
// for 2^20 voxels per axis since the centre is taken as lo + hi).
std::uint64_t mortonKey(const VoxelBox& box) {
  const auto spread = [](std::uint64_t v) {
    v &= 0x1FFFFF;
    v = (v | v << 32) & 0x1F00000000FFFFULL;
    v = (v | v << 16) & 0x1F0000FF0000FFULL;
    v = (v | v << 8) & 0x100F00F00F00F00FULL;
    v = (v | v << 4) & 0x10C30C30C30C30C3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
  };
  return spread(static_cast<std::uint64_t>(box.lo.x + box.hi.x)) |
         spread(static_cast<std::uint64_t>(box.lo.y + box.hi.y)) << 1 |
         spread(static_cast<std::uint64_t>(box.lo.z + box.hi.z)) << 2;
}

// Regions in Z-order of their boxes (stable): regions close in space get close ids, so the
// per-region arrays of the graph build and of the queries are read with locality. Returns the
// old position of each region. The regions are moved in place, cycle by cycle, so no second
// array of them is held at the end of the cover (where the build's memory peaks).
std::vector<std::size_t> sortSpatially(std::vector<Region>& regions) {
  std::vector<std::pair<std::uint64_t, std::size_t>> keys(regions.size());
  for (std::size_t i = 0; i < regions.size(); ++i)
    keys[i] = {mortonKey(regions[i].box), i};
  std::sort(keys.begin(), keys.end());
  std::vector<std::size_t> order;
  order.reserve(regions.size());
  for (const auto& k : keys)
    order.push_back(k.second);
  std::vector<char> placed(regions.size(), 0);
  for (std::size_t start = 0; start < regions.size(); ++start) {
    if (placed[start]) continue;
    // Position k takes the region at order[k]; the cycle through `start` ends where start's
    // own region goes.
    Region first = std::move(regions[start]);
    std::size_t k = start;
    for (;;) {
      placed[k] = 1;
      const std::size_t from = order[k];
      if (from == start) {
        regions[k] = std::move(first);
        break;
      }
      regions[k] = std::move(regions[from]);
      k = from;
    }
  }
  return order;
}

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

void RoadmapOptions::validate() const {
  robot.validate();
  cover.validate();
  graph.validate();
  if (!(std::isfinite(min_free_component_m3) && min_free_component_m3 >= 0.0)) {
    throwInputError("RoadmapOptions.min_free_component_m3 must be finite and >= 0, got ",
                    min_free_component_m3);
  }
  if (!(std::isfinite(min_free_component_m2) && min_free_component_m2 >= 0.0)) {
    throwInputError("RoadmapOptions.min_free_component_m2 must be finite and >= 0, got ",
                    min_free_component_m2);
  }
}

const char* toString(RoadmapStatus status) {
  switch (status) {
    case RoadmapStatus::kOk:
      return "ok";
    case RoadmapStatus::kComponentMismatch:
      return "component_mismatch";
    case RoadmapStatus::kNoFreeSpace:
      return "no_free_space";
  }
  return "unknown";
}

namespace {

bool isFreeVoxel(const OccupancyGrid& grid, std::size_t v) {
  return grid.at(v) == kFree;
}

/// Regions per chunk of the passes over the regions' voxels (regions vary in size along the
/// list, so the threads take chunks, runOnChunks).
constexpr std::size_t kRegionChunk = 256;

// Calls part(begin, end) on `threads` threads for contiguous ranges of [0, voxels) that start
// at multiples of 64, so that no word of a bit array over the voxels is shared by two parts.
void onVoxelRanges(int threads, std::size_t voxels,
                   const std::function<void(std::size_t, std::size_t)>& part) {
  runOnRanges(std::max(1, threads), (voxels + 63) / 64,
              [&](int, std::size_t first, std::size_t last) {
                part(64 * first, std::min(voxels, 64 * last));
              });
}

// The fraction of the free voxels of `map` (a grid here, its bits below) that `covered` marks.
template <class Map>
double fractionOfFree(const Map& map, const std::vector<std::uint64_t>& covered, int threads) {
  std::atomic<std::size_t> covered_free{0}, free{0};
  onVoxelRanges(threads, map.size(), [&](std::size_t begin, std::size_t end) {
    std::size_t c = 0, f = 0;
    for (std::size_t v = begin; v < end; ++v) {
      if (!isFreeVoxel(map, v)) continue;
      ++f;
      if (testBit(covered, v)) ++c;
    }
    covered_free += c;
    free += f;
  });
  return free ? static_cast<double>(covered_free) / static_cast<double>(free) : 1.0;
}
// The same, a word of the occupancy bits at a time.
double fractionOfFree(const OccupancyBits& map, const std::vector<std::uint64_t>& covered,
                      int threads) {
  const std::vector<std::uint64_t>& occupied = map.words();
  const std::size_t voxels = map.size();
  std::atomic<std::size_t> covered_free{0}, free{0};
  runOnRanges(std::max(1, threads), (voxels + 63) / 64,
              [&](int, std::size_t first, std::size_t last) {
                std::size_t c = 0, f = 0;
                for (std::size_t w = first; w < last; ++w) {
                  const std::size_t bits = std::min<std::size_t>(64, voxels - 64 * w);
                  const std::uint64_t in_map =
                      bits == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
                  const std::uint64_t free_bits = ~occupied[w] & in_map;
                  f += static_cast<std::size_t>(__builtin_popcountll(free_bits));
                  c += static_cast<std::size_t>(__builtin_popcountll(free_bits & covered[w]));
                }
                covered_free += c;
                free += f;
              });
  return free ? static_cast<double>(covered_free) / static_cast<double>(free) : 1.0;
}

/// Which of the voxels x0..x1 of map row (y, z) have their centres in a polytope
/// (HPolytope::contains, its default tolerance): none when lo > hi; else those of sure_lo..sure_hi
/// for certain, and those of lo..hi outside it (all of lo..hi when sure_lo > sure_hi) to be tested
/// one by one.
struct RowCentres {
  int lo = 0, hi = -1, sure_lo = 0, sure_hi = -1;
};

/// The centres of a row inside a convex polytope are an interval, and so are those that
/// contains() accepts (each row's computed value grows with x); a voxel whose centre is farther
/// from a row's plane than that row's rounding margin is decided by the interval's ends, the few
/// others are tested.
RowCentres rowCentresInside(const HPolytope& polytope, const VoxelFrame& frame, int x0, int x1,
                            int y, int z) {
  const Vec3 first = frame.centreOf(Voxel{x0, y, z});
  const double res = frame.resolutionM();
  // Index bounds of the centres every row accepts for sure (inner) and of those some row may
  // accept (outer), as doubles clamped to the row part.
  double inner_lo = x0, inner_hi = x1, outer_lo = x0, outer_hi = x1;
  for (int i = 0; i < polytope.rows(); ++i) {
    const double ax = polytope.A()(i, 0), ay = polytope.A()(i, 1), az = polytope.A()(i, 2);
    const double rest = polytope.b()[i] + kGeometryTolerance - ay * first.y() - az * first.z();
    if (ax == 0.0) {
      // The row's value is the same at every centre of the row part (contains() adds the x
      // term, a zero, to the same two products).
      if (ay * first.y() + az * first.z() > polytope.b()[i] + kGeometryTolerance) return {};
      continue;
    }
    // Centre index where the row's plane crosses the row, and the margin, in voxels.
    const double cross = ((rest / ax - frame.cornerM().x()) / res) - 0.5;
    const double margin = 1e-9 *
                              (1.0 + std::abs(polytope.b()[i]) + std::abs(ay * first.y()) +
                               std::abs(az * first.z()) + std::abs(ax * first.x())) /
                              (std::abs(ax) * res) +
                          1e-9;
    // A row almost along the x axis: no interval to trust, every voxel is tested.
    if (!std::isfinite(cross) || !std::isfinite(margin)) return {x0, x1, x0, x0 - 1};
    if (ax > 0.0) {
      inner_hi = std::min(inner_hi, cross - margin);
      outer_hi = std::min(outer_hi, cross + margin);
    } else {
      inner_lo = std::max(inner_lo, cross + margin);
      outer_lo = std::max(outer_lo, cross - margin);
    }
  }
  RowCentres out;
  out.lo = static_cast<int>(std::ceil(std::clamp(outer_lo, double(x0), double(x1) + 1)));
  out.hi = static_cast<int>(std::floor(std::clamp(outer_hi, double(x0) - 1, double(x1))));
  if (out.lo > out.hi) return {};
  out.sure_lo =
      static_cast<int>(std::ceil(std::clamp(inner_lo, double(out.lo), double(out.hi) + 1)));
  out.sure_hi =
      static_cast<int>(std::floor(std::clamp(inner_hi, double(out.lo) - 1, double(out.hi))));
  return out;
}

/// inside(a, b) for the certain run of `row` and test(x) for its voxels to test.
template <class Inside, class Test>
void forRowCentres(const RowCentres& row, Inside&& inside, Test&& test) {
  if (row.lo > row.hi) return;
  if (row.sure_lo > row.sure_hi) {
    for (int x = row.lo; x <= row.hi; ++x)
      test(x);
    return;
  }
  for (int x = row.lo; x < row.sure_lo; ++x)
    test(x);
  inside(row.sure_lo, row.sure_hi);
  for (int x = row.sure_hi + 1; x <= row.hi; ++x)
    test(x);
}

/// rowCentresInside for the row parts of one region's polytope, remembering, when the polytope is
/// a prism (isPrism: every row with a z coefficient is a plane of constant z, as for most regions
/// of an extruded floor plan), the last result of each map row y of the region's box: a prism's
/// result for a row part depends on z only through those planes, and a zero z coefficient times
/// z adds an exact zero, so the remembered result sets the bits rowCentresInside's would.
class PrismRows {
 public:
  PrismRows(const HPolytope& polytope, const VoxelFrame& frame, const VoxelBox& box)
      : polytope_(polytope), frame_(frame), y0_(box.lo.y) {
    if (isPrism(polytope))
      last_.resize(static_cast<std::size_t>(std::max(0, box.hi.y - box.lo.y + 1)));
  }

  RowCentres at(int x0, int x1, int y, int z) {
    // Not a prism, or a row outside the box (a grid of a roadmap put together by hand).
    if (y < y0_ || y - y0_ >= static_cast<int>(last_.size()))
      return rowCentresInside(polytope_, frame_, x0, x1, y, z);
    if (z != z_) {
      z_ = z;
      z_inside_ = layerInside(z);
    }
    if (!z_inside_) return {};
    Last& last = last_[static_cast<std::size_t>(y - y0_)];
    if (!last.valid || last.x0 != x0 || last.x1 != x1) {
      last = Last{true, x0, x1, rowCentresInside(polytope_, frame_, x0, x1, y, z)};
    }
    return last.row;
  }

 private:
  // Whether layer z's centres meet the planes of constant z (as rowCentresInside tests them).
  bool layerInside(int z) const {
    const double cz = frame_.centreOf(Voxel{0, 0, z}).z();
    for (int i = 0; i < polytope_.rows(); ++i) {
      const double ax = polytope_.A()(i, 0), ay = polytope_.A()(i, 1), az = polytope_.A()(i, 2);
      if (ax != 0.0 || ay != 0.0) continue;
      if (az * cz > polytope_.b()[i] + kGeometryTolerance) return false;
    }
    return true;
  }

  struct Last {
    bool valid = false;
    int x0 = 0, x1 = -1;
    RowCentres row;
  };
  const HPolytope& polytope_;
  const VoxelFrame& frame_;
  int y0_;
  int z_ = std::numeric_limits<int>::min();  // the layer z_inside_ is of (none yet)
  bool z_inside_ = false;
  std::vector<Last> last_;
};

/// The grid coverage and the centre coverage of a cover.
struct CoverageFigures {
  double grid = 0.0;
  double centre = 0.0;
};

template <class Map>
CoverageFigures coverageOf(const Map& map, const std::vector<Region>& regions, int threads) {
  // Region by region, in chunks of regions on the threads (runOnChunks; the regions' sizes
  // vary along the list), a row part of its grid at a time, in one pass for both figures: the
  // part's voxels are in the grid cover, and a centre counts once some polytope of a grid
  // holding its voxel contains it. Bits are only ever set, so the threads' races decide nothing
  // but who sets them.
  const VoxelFrame& frame = map.frame();
  const int nx = frame.dims().x();
  std::vector<std::uint64_t> in_grid((map.size() + 63) / 64, 0);
  std::vector<std::uint64_t> covered((map.size() + 63) / 64, 0);
  runOnChunks(
      std::max(1, threads), regions.size(), kRegionChunk, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          const Region& r = regions[i];
          PrismRows rows(r.polytope, frame, r.box);
          r.voxels.forEachRowPart(nx, [&](std::uint32_t v, std::uint32_t count) {
            VOXROAD_ASSERT(v + std::uint64_t{count} <= map.size(), "a grid voxel outside the map");
            setBitsAtomically(in_grid, v, v + std::uint64_t{count} - 1);
            const Voxel at = frame.voxelOfIndex(v);
            const std::uint64_t row = v - static_cast<std::uint64_t>(at.x);
            forRowCentres(
                rows.at(at.x, at.x + static_cast<int>(count) - 1, at.y, at.z),
                [&](int a, int b) {
                  setBitsAtomically(covered, row + static_cast<std::uint64_t>(a),
                                    row + static_cast<std::uint64_t>(b));
                },
                [&](int x) {
                  const std::uint64_t u = row + static_cast<std::uint64_t>(x);
                  std::uint64_t* word = &covered[u / 64];
                  const std::uint64_t bit = std::uint64_t{1} << (u % 64);
                  if ((__atomic_load_n(word, __ATOMIC_RELAXED) & bit) ||
                      !r.polytope.contains(frame.centreOf(Voxel{x, at.y, at.z})))
                    return;
                  __atomic_fetch_or(word, bit, __ATOMIC_RELAXED);
                });
            return true;
          });
        }
      });
  return {fractionOfFree(map, in_grid, threads), fractionOfFree(map, covered, threads)};
}

}  // namespace

double centreCoverage(const OccupancyGrid& grid, const std::vector<Region>& regions, int threads) {
  return coverageOf(grid, regions, threads).centre;
}

double gridCoverage(const OccupancyGrid& grid, const std::vector<Region>& regions, int threads) {
  return coverageOf(grid, regions, threads).grid;
}

namespace {

// The axis box of two face-adjacent free voxels as a region. Its polytope contains both voxels'
// boxes, so it intersects, with interior, every polytope that contains a point strictly inside
// either box: the bridge that joins two graph components touching at that face.
Region boxRegion(const VoxelFrame& frame, std::size_t a, std::size_t b) {
  Region r;
  const Voxel va = frame.voxelOfIndex(a), vb = frame.voxelOfIndex(b);
  r.seed = va;
  r.voxels = {static_cast<std::uint32_t>(std::min(a, b)),
              static_cast<std::uint32_t>(std::max(a, b))};
  r.box = VoxelBox{Voxel{std::min(va.x, vb.x), std::min(va.y, vb.y), std::min(va.z, vb.z)},
                   Voxel{std::max(va.x, vb.x), std::max(va.y, vb.y), std::max(va.z, vb.z)}};
  r.shape = RegionShape{};
  r.polytope_raw = rawPolytopeOf(frame, r.box, *r.shape);
  r.polytope = r.polytope_raw;
  const Vec3 lo = frame.minCornerOf(r.box.lo);
  const Vec3 hi = frame.minCornerOf(Voxel{r.box.hi.x + 1, r.box.hi.y + 1, r.box.hi.z + 1});
  r.interior_point_m = 0.5 * (lo + hi);
  r.inscribed_radius_m = 0.5 * frame.resolutionM();
  return r;
}

// Fractions of a voxel at which points are tested for "some polytope has interior in this
// voxel's box": the centre, then the centres of its eight octants.
constexpr double kProbe[9][3] = {{0.5, 0.5, 0.5},    {0.25, 0.25, 0.25}, {0.75, 0.25, 0.25},
                                 {0.25, 0.75, 0.25}, {0.75, 0.75, 0.25}, {0.25, 0.25, 0.75},
                                 {0.75, 0.25, 0.75}, {0.25, 0.75, 0.75}, {0.75, 0.75, 0.75}};

// The regions (ascending ids) whose convex grids hold each voxel of a chosen set: the voxel
// index for the few voxels the connectivity repair looks at, found in one pass over the grids
// (a region whose box meets no 8^3 cell with a chosen voxel is skipped). The whole map's index
// would hold every grid voxel (721.7 M on the nav2 warehouse, 6.2 per free voxel).
class SparseVoxelRegions {
 public:
  SparseVoxelRegions(const VoxelFrame& frame, const std::vector<Region>& regions,
                     const std::vector<std::uint64_t>& chosen) {
    const Vec3i dims = frame.dims();
    const Vec3i cells((dims.x() + 7) / 8, (dims.y() + 7) / 8, (dims.z() + 7) / 8);
    std::vector<std::uint8_t> cell_has(static_cast<std::size_t>(cells.prod()), 0);
    for (std::size_t w = 0; w < chosen.size(); ++w) {
      for (std::uint64_t bits = chosen[w]; bits != 0; bits &= bits - 1) {
        const Voxel v =
            frame.voxelOfIndex(64 * w + static_cast<std::size_t>(__builtin_ctzll(bits)));
        cell_has[static_cast<std::size_t>(v.x / 8 +
                                          cells.x() * (v.y / 8 + cells.y() * (v.z / 8)))] = 1;
      }
    }
    std::vector<std::uint64_t> pairs;  // voxel << 32 | region
    for (std::size_t r = 0; r < regions.size(); ++r) {
      const VoxelBox& b = regions[r].box;
      bool meets = false;
      for (int z = b.lo.z / 8; z <= b.hi.z / 8 && !meets; ++z)
        for (int y = b.lo.y / 8; y <= b.hi.y / 8 && !meets; ++y)
          for (int x = b.lo.x / 8; x <= b.hi.x / 8 && !meets; ++x)
            meets = cell_has[static_cast<std::size_t>(x + cells.x() * (y + cells.y() * z))] != 0;
      if (!meets) continue;
      regions[r].voxels.forEachRun([&](std::uint32_t first, std::uint32_t count) {
        const std::uint64_t end = first + std::uint64_t{count};
        for (std::optional<std::uint64_t> v = firstSetBit(chosen, first, end); v;
             v = firstSetBit(chosen, *v + 1, end)) {
          pairs.push_back(*v << 32 | r);
        }
      });
    }
    std::sort(pairs.begin(), pairs.end());
    voxels_.reserve(pairs.size());
    ids_.reserve(pairs.size());
    for (const std::uint64_t p : pairs) {
      voxels_.push_back(static_cast<std::uint32_t>(p >> 32));
      ids_.push_back(static_cast<std::uint32_t>(p));
    }
  }
  /// The regions holding voxel `v`; empty for a voxel that was not chosen.
  VoxelRegionIndex::Span at(std::size_t v) const {
    const auto range = std::equal_range(voxels_.begin(), voxels_.end(), v);
    const auto first = static_cast<std::size_t>(range.first - voxels_.begin());
    return {ids_.data() + first, static_cast<std::size_t>(range.second - range.first)};
  }

 private:
  std::vector<std::uint32_t> voxels_;
  std::vector<std::uint32_t> ids_;
};

// Probe point `f` of kProbe in the voxel whose box has its low corner at `lo`.
Vec3 probePoint(const Vec3& lo, double res, const double (&f)[3]) {
  return lo + res * Vec3(f[0], f[1], f[2]);
}

// Whether polytope `r` contains a point strictly inside voxel v's box (one of kProbe).
bool meetsVoxel(const VoxelFrame& frame, const Region& r, std::size_t v) {
  const Vec3 lo = frame.minCornerOf(frame.voxelOfIndex(v));
  for (const auto& f : kProbe) {
    if (r.polytope.contains(probePoint(lo, frame.resolutionM(), f), 0.0)) return true;
  }
  return false;
}

// The labels the connectivity repair works with, one per graph component. A component alone in
// its free component needs no bridge, and no voxel of that free component lies in another
// component's grid (a grid's voxels are face-connected, so they lie in one free component): all
// such components share label 0. The others get 1, 2, ... in order. On the nav2 warehouse at
// 0.015 m, 351 components make 57 labels, which fit the repair's per-voxel arrays in a byte.
struct RepairLabels {
  std::vector<int> of_component;
  int count = 0;
};

// `free_component[c]`: the free component of graph component c's regions.
RepairLabels repairLabels(const std::vector<int>& free_component, int free_components) {
  std::vector<int> components_in(static_cast<std::size_t>(free_components), 0);
  for (const int f : free_component)
    ++components_in[static_cast<std::size_t>(f)];
  RepairLabels labels;
  labels.count = 1;
  labels.of_component.reserve(free_component.size());
  for (const int f : free_component)
    labels.of_component.push_back(components_in[static_cast<std::size_t>(f)] == 1 ? 0
                                                                                  : labels.count++);
  return labels;
}

// Repair label (RepairLabels) of a region whose polytope contains a point strictly inside the
// voxel's box (so the polytope meets the box with interior), or -1: the probes in order, for
// each the regions `at` in ascending order.
int voxelLabel(const VoxelFrame& frame, const std::vector<Region>& regions,
               VoxelRegionIndex::Span at, const ComponentLabels& components,
               const RepairLabels& labels, std::size_t v) {
  if (at.empty()) return -1;
  const Vec3 lo = frame.minCornerOf(frame.voxelOfIndex(v));
  for (const auto& f : kProbe) {
    const Vec3 p = probePoint(lo, frame.resolutionM(), f);
    for (std::uint32_t r : at) {
      if (regions[r].polytope.contains(p, 0.0)) {
        return labels.of_component[static_cast<std::size_t>(components.component[r])];
      }
    }
  }
  return -1;
}

// Pass 2 of bridgeRegionsWith: a breadth-first search from every labelled voxel through the
// unlabelled free ones (`label`: a free voxel's repair label or -1, -2 for an occupied one); when
// the search from one set of `sets` reaches a voxel of another set, the path becomes a chain of
// bridges, appended to `bridges`. Its start voxels are found on `threads` threads.
template <class Label>
void bridgeThroughUnlabelled(const OccupancyBits& map, HugePageVector<Label>& label,
                             DisjointSets& sets, std::vector<Region>& bridges, int threads) {
  const Vec3i d = map.frame().dims();
  const std::size_t strides[3] = {
      1, static_cast<std::size_t>(d.x()),
      static_cast<std::size_t>(d.x()) * static_cast<std::size_t>(d.y())};
  const int dims[3] = {d.x(), d.y(), d.z()};
  // The set the search reached a voxel from: a labelled voxel's own label, so the labels'
  // storage is reused (-1: not reached, -2: occupied). The voxels it reaches are the unlabelled
  // ones, few (6,589 of the nav2 warehouse's 141 M free and occupied voxels), so the axis and
  // side each was reached from are kept by voxel, not in a byte per voxel of the map.
  HugePageVector<Label>& origin = label;
  std::unordered_map<std::size_t, std::uint8_t> came_from;
  std::vector<std::size_t> queue;
  const auto forEachFreeNeighbour = [&](std::size_t v, int x, int y, int z, auto&& visit) {
    const int c[3] = {x, y, z};
    for (int axis = 0; axis < 3; ++axis) {
      if (c[axis] > 0 && !map.occupied(v - strides[axis])) visit(v - strides[axis]);
      if (c[axis] + 1 < dims[axis] && !map.occupied(v + strides[axis])) {
        visit(v + strides[axis]);
      }
    }
  };
  const auto forEachFreeNeighbourOf = [&](std::size_t v, auto&& visit) {
    const Voxel c = map.frame().voxelOfIndex(v);
    forEachFreeNeighbour(v, c.x, c.y, c.z, visit);
  };
  // Pass 1 already joined every pair of face-adjacent labelled voxels, so the search starts
  // only from labelled voxels next to an unlabelled free one (in the same order; the others
  // would find nothing to do), and not from label 0: its free components hold one graph
  // component each, so their searches would find no other set (and the others' searches never
  // enter them; skipping them changes no union and no bridge).
  // Found on all threads in chunks of map rows, joined in row order.
  {
    constexpr std::size_t kChunkRows = 64;
    const std::size_t rows = static_cast<std::size_t>(d.y()) * static_cast<std::size_t>(d.z());
    std::vector<std::vector<std::size_t>> starts((rows + kChunkRows - 1) / kChunkRows);
    runOnChunks(threads, rows, kChunkRows, [&](std::size_t first_row, std::size_t end_row) {
      std::vector<std::size_t>& found = starts[first_row / kChunkRows];
      for (std::size_t row = first_row; row < end_row; ++row) {
        const int y = static_cast<int>(row % static_cast<std::size_t>(d.y()));
        const int z = static_cast<int>(row / static_cast<std::size_t>(d.y()));
        std::size_t v = row * static_cast<std::size_t>(d.x());
        for (int x = 0; x < d.x(); ++x, ++v) {
          if (origin[v] <= 0) continue;
          bool next_to_unlabelled = false;
          forEachFreeNeighbour(v, x, y, z,
                               [&](std::size_t w) { next_to_unlabelled |= origin[w] < 0; });
          if (next_to_unlabelled) found.push_back(v);
        }
      }
    });
    for (const std::vector<std::size_t>& part : starts)
      queue.insert(queue.end(), part.begin(), part.end());
  }
  // came_from: 1 + 2 * axis for the voxel below on that axis, 2 + 2 * axis for the one above.
  const auto cameFrom = [&](std::size_t w, std::size_t v) {
    for (std::uint8_t axis = 0; axis < 3; ++axis) {
      if (v + strides[axis] == w) return static_cast<std::uint8_t>(1 + 2 * axis);
      if (w + strides[axis] == v) return static_cast<std::uint8_t>(2 + 2 * axis);
    }
    VOXROAD_ASSERT(false, "the search steps to a face neighbour");
    return std::uint8_t{0};
  };
  auto chain = [&](std::size_t v) {  // bridges from v back to its labelled origin
    for (auto it = came_from.find(v); it != came_from.end(); it = came_from.find(v)) {
      const std::uint8_t step = it->second;
      const std::size_t stride = strides[(step - 1) / 2];
      const std::size_t p = step % 2 == 1 ? v - stride : v + stride;
      bridges.push_back(boxRegion(map.frame(), p, v));
      v = p;
    }
  };
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t v = queue[head];
    forEachFreeNeighbourOf(v, [&](std::size_t w) {
      if (origin[w] < 0) {
        origin[w] = origin[v];
        came_from.emplace(w, cameFrom(w, v));
        queue.push_back(w);
      } else if (sets.unite(static_cast<std::size_t>(origin[w]),
                            static_cast<std::size_t>(origin[v]))) {
        chain(v);
        chain(w);
        bridges.push_back(boxRegion(map.frame(), v, w));
      }
    });
  }
}

// Merges label c of a region into the labels of its grid voxels first..last (a run): a voxel's
// label moves from `none` to c, and from another label to -1 (several components); -2
// (occupied) stays. A 64-bit word of labels at a time, atomically (other threads merge other
// regions into the same words): most words already hold c in every lane of the run, which one
// load and a compare tell. `labels` has room for whole words (padding lanes are never merged).
template <class Label>
void mergeRunLabel(Label* labels, std::size_t first, std::size_t last, Label c, Label none) {
  using Word = std::uint64_t __attribute__((may_alias));
  constexpr std::size_t kLanes = sizeof(Word) / sizeof(Label);
  using Lane = std::make_unsigned_t<Label>;
  VOXROAD_ASSERT(first <= last, "a run of a grid is not empty");
  VOXROAD_ASSERT(reinterpret_cast<std::uintptr_t>(labels) % alignof(std::uint64_t) == 0,
                 "labels are aligned for whole words");
  Word* const words = reinterpret_cast<Word*>(labels);
  Label all_lanes[kLanes];
  std::fill_n(all_lanes, kLanes, c);
  Word all_c;
  std::memcpy(&all_c, all_lanes, sizeof(Word));
  for (std::size_t w = first / kLanes; w <= last / kLanes; ++w) {
    const std::size_t lo = std::max(first, w * kLanes) - w * kLanes;
    const std::size_t hi = std::min(last, w * kLanes + kLanes - 1) - w * kLanes;
    // The mask of lanes lo..hi laid out as the lanes are (memcpy): no assumption on byte order.
    Lane in_run[kLanes] = {};
    for (std::size_t k = lo; k <= hi; ++k)
      in_run[k] = static_cast<Lane>(~Lane{0});
    Word mask;
    std::memcpy(&mask, in_run, sizeof(Word));
    Word now = __atomic_load_n(&words[w], __ATOMIC_RELAXED);
    while (((now ^ all_c) & mask) != 0) {
      Label lanes[kLanes];
      std::memcpy(lanes, &now, sizeof(Word));
      for (std::size_t k = lo; k <= hi; ++k) {
        if (lanes[k] != -2) lanes[k] = lanes[k] == none || lanes[k] == c ? c : Label{-1};
      }
      Word next;
      std::memcpy(&next, lanes, sizeof(Word));
      if (next == now || __atomic_compare_exchange_n(&words[w], &now, next, true, __ATOMIC_RELAXED,
                                                     __ATOMIC_RELAXED))
        break;
    }
  }
}

// Joins graph components that lie in one free-space component with box regions of two voxels
// (see boxRegion). Pass 1 bridges face-adjacent voxels whose boxes meet polytopes of different
// components; pass 2 threads chains of bridges through voxels whose boxes meet no polytope.
template <class Label>
std::vector<Region> bridgeRegionsWith(const OccupancyBits& map, const std::vector<Region>& regions,
                                      const ComponentLabels& components, const RepairLabels& labels,
                                      int free_components, int threads) {
  // The one repair label of each voxel's regions: -1 for none or several, -2 for occupied; made
  // region by region (kNone: no region yet).
  // The per-voxel arrays are hundreds of MB on large maps: huge pages make their first touch
  // several times cheaper (huge_page_allocator.hpp).
  constexpr Label kNone = -3;
  threads = std::max(1, threads);
  // Whole words of labels for mergeRunLabel.
  constexpr std::size_t kLabelsPerWord = sizeof(std::uint64_t) / sizeof(Label);
  HugePageVector<Label> uniform((map.size() + kLabelsPerWord - 1) / kLabelsPerWord * kLabelsPerWord,
                                -2);
  onVoxelRanges(threads, map.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      if (!map.occupied(v)) uniform[v] = kNone;
    }
  });
  // In chunks of regions: a voxel's value only moves from kNone to a label to -1,
  // whatever the order of the regions that update it.
  runOnChunks(threads, regions.size(), kRegionChunk, [&](std::size_t begin, std::size_t end) {
    for (std::size_t r = begin; r < end; ++r) {
      const auto c = static_cast<Label>(
          labels.of_component[static_cast<std::size_t>(components.component[r])]);
      regions[r].voxels.forEachRun([&](std::uint32_t first, std::uint32_t count) {
        VOXROAD_ASSERT(first + std::uint64_t{count} <= map.size(), "a grid voxel outside the map");
        mergeRunLabel(uniform.data(), first, first + std::size_t{count} - 1, c, kNone);
      });
    }
  });
  onVoxelRanges(threads, map.size(), [&](std::size_t begin, std::size_t end) {
    for (std::size_t v = begin; v < end; ++v) {
      if (uniform[v] == kNone) uniform[v] = -1;
    }
  });
  const Vec3i d = map.frame().dims();
  const std::size_t strides[3] = {
      1, static_cast<std::size_t>(d.x()),
      static_cast<std::size_t>(d.x()) * static_cast<std::size_t>(d.y())};
  const int dims[3] = {d.x(), d.y(), d.z()};
  // visit(v, w) for each free face neighbour w above free voxel v (at c), by axis (v must be
  // free: the callers test it, or pass probed voxels, which are).
  const auto forwardPairsOf = [&](std::size_t v, const Voxel& c, auto&& visit) {
    const int at[3] = {c.x, c.y, c.z};
    for (int axis = 0; axis < 3; ++axis) {
      if (at[axis] + 1 >= dims[axis]) continue;
      const std::size_t w = v + strides[axis];
      if (uniform[w] != -2) visit(v, w);
    }
  };
  // A pair of voxels whose regions all lie in one component c never needs a bridge.
  const auto mayNeedBridge = [&](std::size_t u, std::size_t v) {
    return uniform[u] < 0 || uniform[u] != uniform[v];
  };
  // Sets of labels; set_count counts those of the components.
  DisjointSets sets(static_cast<std::size_t>(labels.count));
  int set_count = components.count;
  std::vector<Region> bridges;
  {
    // Labels are probed lazily: a voxel whose regions all lie in one component c can only have
    // label c or none, so a pair of such voxels with the same c never needs a bridge. The voxels
    // that can be probed (those of the other pairs, and every voxel of several components) get
    // their regions listed (freed at the end of this block, before the search of pass 2).
    // On ranges of voxels; a pair's upper voxel may lie in a later range, so the bits are set
    // atomically (a bit is only ever set).
    std::vector<std::uint64_t> probed((map.size() + 63) / 64, 0);
    const auto probe = [&probed](std::size_t v) {
      __atomic_fetch_or(&probed[v / 64], std::uint64_t{1} << (v % 64), __ATOMIC_RELAXED);
    };
    onVoxelRanges(threads, map.size(), [&](std::size_t begin, std::size_t end) {
      Voxel c = map.frame().voxelOfIndex(begin);
      for (std::size_t v = begin; v < end; ++v) {
        if (uniform[v] != -2) {
          if (uniform[v] == -1) probe(v);
          forwardPairsOf(v, c, [&](std::size_t a, std::size_t b) {
            if (!mayNeedBridge(a, b)) return;
            probe(a);
            probe(b);
          });
        }
        if (++c.x == d.x()) {
          c.x = 0;
          if (++c.y == d.y()) {
            c.y = 0;
            ++c.z;
          }
        }
      }
    });
    const SparseVoxelRegions at(map.frame(), regions, probed);
    // The labels of the probed voxels (a small part of the map), by rank among them.
    std::vector<std::uint32_t> probed_before(probed.size() + 1, 0);
    for (std::size_t w = 0; w < probed.size(); ++w)
      probed_before[w + 1] =
          probed_before[w] + static_cast<std::uint32_t>(__builtin_popcountll(probed[w]));
    const auto rankOf = [&](std::size_t v) {
      VOXROAD_ASSERT(testBit(probed, v), "only probed voxels are labelled one by one");
      const std::uint64_t below = probed[v / 64] & ((std::uint64_t{1} << (v % 64)) - 1);
      return probed_before[v / 64] + static_cast<std::size_t>(__builtin_popcountll(below));
    };
    constexpr Label kUnknown = -2;
    std::vector<Label> probed_label(probed_before.back(), kUnknown);
    auto labelOf = [&](std::size_t v) {
      Label& l = probed_label[rankOf(v)];
      if (l == kUnknown)
        l = static_cast<Label>(voxelLabel(map.frame(), regions, at.at(v), components, labels, v));
      return l;
    };
    // Every probed voxel's label first, on all threads: each is its own entry and depends on
    // the voxel only. In chunks of words of the probed bits, which the threads take in turn (the
    // probed voxels cluster).
    constexpr std::size_t kChunkWords = 1024;
    const std::size_t chunks = (probed.size() + kChunkWords - 1) / kChunkWords;
    const auto forProbedIn = [&](std::size_t chunk, auto&& f) {
      for (std::size_t word = chunk * kChunkWords;
           word < std::min(probed.size(), (chunk + 1) * kChunkWords); ++word) {
        for (std::uint64_t bits = probed[word]; bits != 0; bits &= bits - 1)
          f(64 * word + static_cast<std::size_t>(__builtin_ctzll(bits)));
      }
    };
    runEach(threads, chunks, [&](std::size_t chunk) { forProbedIn(chunk, labelOf); });
    // The pairs in the order of their lower voxels, then by axis: a pair that may need a
    // bridge has both voxels probed, so only the probed voxels are visited. Only pairs of two
    // different labels can join two sets: they are listed on all threads, chunk by chunk, and
    // then joined in that order. A chunk lists a pair of labels once: after its first pair the
    // two labels are in one set, so a later pair of them joins nothing.
    struct Join {
      std::size_t u, v;
      int lu, lv;
    };
    std::vector<std::vector<Join>> joins(chunks);
    runEach(threads, chunks, [&](std::size_t chunk) {
      std::unordered_set<std::uint64_t> listed;
      forProbedIn(chunk, [&](std::size_t p) {
        forwardPairsOf(p, map.frame().voxelOfIndex(p), [&](std::size_t u, std::size_t v) {
          if (!mayNeedBridge(u, v)) return;
          const int lu = labelOf(u), lv = lu >= 0 ? labelOf(v) : -1;
          VOXROAD_ASSERT(lu < 0 || lv < 0 || (lu == 0) == (lv == 0),
                         "a region of a graph component alone in its free component meets another");
          if (lu < 0 || lv < 0 || lu == lv) return;
          const auto key = static_cast<std::uint64_t>(std::min(lu, lv)) << 32 |
                           static_cast<std::uint32_t>(std::max(lu, lv));
          if (listed.insert(key).second) joins[chunk].push_back({u, v, lu, lv});
        });
      });
    });
    for (const std::vector<Join>& chunk : joins) {
      for (const Join& j : chunk) {
        if (sets.unite(static_cast<std::size_t>(j.lu), static_cast<std::size_t>(j.lv))) {
          bridges.push_back(boxRegion(map.frame(), j.u, j.v));
          --set_count;
        }
      }
    }
    if (set_count <= free_components) return bridges;
    // Pass 2 needs every free voxel's label first: the probed ones have theirs (above); any
    // other has regions of one component c, so its label is c when one of them meets its box
    // (tested region by region), else none. The labels then replace `uniform` in place.
    // In chunks of regions: a bit is only ever set.
    std::vector<std::uint64_t> meets(probed.size(), 0);
    runOnChunks(threads, regions.size(), kRegionChunk, [&](std::size_t begin, std::size_t end) {
      for (std::size_t r = begin; r < end; ++r) {
        for (const std::uint32_t v : regions[r].voxels) {
          std::uint64_t* word = &meets[v / 64];
          const std::uint64_t bit = std::uint64_t{1} << (v % 64);
          if (testBit(probed, v) || (__atomic_load_n(word, __ATOMIC_RELAXED) & bit) ||
              !meetsVoxel(map.frame(), regions[r], v))
            continue;
          __atomic_fetch_or(word, bit, __ATOMIC_RELAXED);
        }
      }
    });
    HugePageVector<Label>& label = uniform;
    onVoxelRanges(threads, map.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t v = begin; v < end; ++v) {
        if (map.occupied(v)) continue;
        if (testBit(probed, v)) {
          label[v] = probed_label[rankOf(v)];
        } else if (!testBit(meets, v)) {
          label[v] = -1;
        }
      }
    });
  }
  bridgeThroughUnlabelled(map, uniform, sets, bridges, threads);
  return bridges;
}

// bridgeRegionsWith on labels (RepairLabels) of a byte when they fit one, else of 16 or 32 bits
// (the two per-voxel arrays are most of the repair's memory).
std::vector<Region> bridgeRegions(const OccupancyBits& map, const std::vector<Region>& regions,
                                  const ComponentLabels& components, const RepairLabels& labels,
                                  int free_components, int threads) {
  if (labels.count - 1 <= std::numeric_limits<std::int8_t>::max()) {
    return bridgeRegionsWith<std::int8_t>(map, regions, components, labels, free_components,
                                          threads);
  }
  if (labels.count - 1 <= std::numeric_limits<std::int16_t>::max()) {
    return bridgeRegionsWith<std::int16_t>(map, regions, components, labels, free_components,
                                           threads);
  }
  return bridgeRegionsWith<std::int32_t>(map, regions, components, labels, free_components,
                                         threads);
}

// Makes the free components of `grid` with less volume than min_m3 occupied; counts them.
/// Makes the free components of fewer than `min_voxels` voxels occupied.
void dropSmallFreeComponents(OccupancyGrid& grid, double min_voxels, RoadmapStats& s) {
  const FreeComponents free = labelFreeComponents(grid);
  std::vector<char> drop(static_cast<std::size_t>(free.count), 0);
  for (int c = 0; c < free.count; ++c) {
    if (static_cast<double>(free.voxel_count[static_cast<std::size_t>(c)]) < min_voxels) {
      drop[static_cast<std::size_t>(c)] = 1;
      ++s.dropped_free_components;
      s.dropped_free_voxels += free.voxel_count[static_cast<std::size_t>(c)];
    }
  }
  if (s.dropped_free_components == 0) return;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const std::int32_t c = free.label[i];
    if (c >= 0 && drop[static_cast<std::size_t>(c)]) grid.set(i, kOccupied);
  }
}

}  // namespace

const char* toString(BuildStage stage) {
  switch (stage) {
    case BuildStage::kInflate:
      return "inflate";
    case BuildStage::kCover:
      return "cover";
    case BuildStage::kGraph:
      return "graph";
    case BuildStage::kBridges:
      return "bridges";
  }
  return "unknown";
}

namespace {

using Clock = std::chrono::steady_clock;

// Reports stages to an optional BuildProgress.
struct StageReporter {
  const BuildProgress& progress;
  void operator()(BuildStage stage, double fraction) const {
    if (progress) progress(stage, fraction);
  }
};

void checkOptions(const OccupancyGrid& map, const RoadmapOptions& options) {
  options.validate();
  if (map.frame().isPlanar() ? options.min_free_component_m3 > 0.0
                             : options.min_free_component_m2 > 0.0) {
    throwInputError(map.frame().isPlanar()
                        ? "RoadmapOptions.min_free_component_m3 is for 3D maps; a 2D map's free "
                          "components are measured by area (min_free_component_m2)"
                        : "RoadmapOptions.min_free_component_m2 is for 2D maps; a 3D map's free "
                          "components are measured by volume (min_free_component_m3)");
  }
}

// The grid the regions are grown on: the map inflated for the body, small free components
// dropped.
// A map the caller gives up (`consumed`) is moved, not copied, for a point robot, and freed
// once inflated otherwise.
OccupancyGrid preparedGrid(const OccupancyGrid& map, OccupancyGrid* consumed,
                           const RoadmapOptions& options, RoadmapStats& s,
                           const StageReporter& report) {
  const auto t0 = Clock::now();
  report(BuildStage::kInflate, 0.0);
  OccupancyGrid grid =
      consumed && options.robot.isPoint()
          ? std::move(*consumed)
          : inflateForBody(map, options.robot, resolveThreads(options.cover.threads));
  if (consumed) *consumed = OccupancyGrid();
  const double res = grid.resolutionM();
  const double min_voxels = grid.frame().isPlanar()
                                ? options.min_free_component_m2 / (res * res)
                                : options.min_free_component_m3 / (res * res * res);
  if (min_voxels > 0.0) dropSmallFreeComponents(grid, min_voxels, s);
  s.inflate_ms = msSince(t0);
  report(BuildStage::kInflate, 1.0);
  return grid;
}

// The content's map and options (the regions and edges are the stages' to fill).
RoadmapContent contentOf(const OccupancyGrid& grid, const RoadmapOptions& options) {
  RoadmapContent content;
  content.setMapFrom(grid);
  content.map.robot = options.robot;
  content.map.source = options.source;
  content.map.unknown_policy = options.unknown_policy;
  content.decomposition = options.cover.decomposition;
  content.cover = options.cover;
  content.cover->threads = CoverOptions{}.threads;  // not part of the result
  // The tiles used are part of the result (an automatic choice is recorded as what it chose).
  content.cover->tile_voxels = resolveTileVoxels(options.cover, grid.frame().dims());
  content.graph = options.graph;
  content.graph->threads = GraphOptions{}.threads;
  return content;
}

// The cover and its edges, from scratch.
void coverAndConnect(const OccupancyGrid& grid, const RoadmapOptions& options,
                     RoadmapContent& content, RoadmapStats& s, const StageReporter& report,
                     const TileCoverer& cover_tiles) {
  auto t0 = Clock::now();
  report(BuildStage::kCover, 0.0);
  content.regions = coverFreeSpace(
      grid, options.cover, &s.cover,
      [&report](double f) { report(BuildStage::kCover, std::min(f, 1.0)); }, cover_tiles);
  sortSpatially(content.regions);
  releaseFreeHeap();
  s.cover_ms = msSince(t0);
  report(BuildStage::kCover, 1.0);
  t0 = Clock::now();
  report(BuildStage::kGraph, 0.0);
  content.edges = confirmedEdges(grid, content.regions, options.graph, &s.graph);
  s.graph_ms = msSince(t0);
}

// The free components of the map and that of each graph component: that of the seed of its
// first region (a grid's voxels are free and face-connected, so they lie in one).
FreeComponentsOfVoxels freeComponentOfEach(const OccupancyGrid& grid,
                                           const std::vector<Region>& regions,
                                           const ComponentLabels& components) {
  std::vector<std::size_t> seeds(static_cast<std::size_t>(components.count),
                                 std::numeric_limits<std::size_t>::max());
  for (std::size_t r = 0; r < regions.size(); ++r) {
    std::size_t& seed = seeds[static_cast<std::size_t>(components.component[r])];
    if (seed == std::numeric_limits<std::size_t>::max()) seed = grid.linearIndex(regions[r].seed);
  }
  return freeComponentsOf(grid, seeds);
}

// After the cover's edges: the bridges, the figures, the roadmap. The grid is freed once the
// free components are counted: the repair and the figures read the content's occupancy bits,
// an eighth of it (1.13 GB of the nav2 warehouse at 0.015 m).
Roadmap finishRoadmap(RoadmapContent content, OccupancyGrid grid, const RoadmapOptions& options,
                      RoadmapStats& s, const StageReporter& report, Clock::time_point t_start) {
  auto t0 = Clock::now();
  const int threads = resolveThreads(options.cover.threads);
  std::vector<Region>& regions = content.regions;
  std::vector<RegionEdgeRecord>& edges = content.edges;
  ComponentLabels components = connectedComponents(regions.size(), edges);
  releaseFreeHeap();
  s.graph_ms += msSince(t0);
  report(BuildStage::kGraph, 1.0);

  const FreeComponentsOfVoxels free = freeComponentOfEach(grid, regions, components);
  const int free_components = free.count;
  s.free_components = free_components;
  OccupancyBits map(grid.frame(), std::move(content.occupancy_bits));
  grid = OccupancyGrid();
  releaseFreeHeap();

  // Connectivity repair: regions of one free component that form several graph components are
  // joined by bridge regions where those components touch.
  t0 = Clock::now();
  report(BuildStage::kBridges, 0.0);
  if (components.count > free_components) {
    std::vector<Region> bridges =
        bridgeRegions(map, regions, components, repairLabels(free.component, free_components),
                      free_components, threads);
    s.bridge_regions = static_cast<int>(bridges.size());
    s.bridge_rounds = 1;
    const std::size_t first_bridge = regions.size();
    // The regions at the bridges' voxels and, for contact edges, at their face neighbours.
    std::vector<std::uint64_t> bridge_voxels((map.size() + 63) / 64, 0);
    for (Region& r : bridges) {
      for (const std::uint32_t v : r.voxels) {
        setBit(bridge_voxels, v);
        if (!options.graph.contact_edges) continue;
        const Voxel at = map.frame().voxelOfIndex(v);
        for (int face = 0; face < 6; ++face) {
          const Voxel next = faceNeighbour(at, face);
          if (map.frame().inside(next)) setBit(bridge_voxels, map.frame().linearIndex(next));
        }
      }
      regions.push_back(std::move(r));
    }
    const SparseVoxelRegions at(map.frame(), regions, bridge_voxels);
    appendEdgesOf(
        map.frame(), regions, [&at](std::size_t v) { return at.at(v); }, first_bridge,
        options.graph, edges, &s.graph);
    components = connectedComponents(regions.size(), edges);
  }
  content.bridge_regions = static_cast<std::size_t>(s.bridge_regions);
  releaseFreeHeap();
  s.bridge_ms = msSince(t0);
  report(BuildStage::kBridges, 1.0);

  s.regions = static_cast<int>(regions.size());
  s.edges = static_cast<std::int64_t>(edges.size());
  s.graph_components = components.count;
  const CoverageFigures coverage = coverageOf(map, regions, threads);
  s.grid_coverage = coverage.grid;
  s.centre_coverage = coverage.centre;
  content.occupancy_bits = std::move(map).words();
  if (free_components == 0) {
    s.status = RoadmapStatus::kNoFreeSpace;
  } else {
    s.status = s.graph_components == free_components ? RoadmapStatus::kOk
                                                     : RoadmapStatus::kComponentMismatch;
  }

  t0 = Clock::now();
  Roadmap roadmap = detail::RoadmapAccess::assemble(std::move(content), std::move(components));
  s.graph_ms += msSince(t0);
  s.total_ms = msSince(t_start);
  return roadmap;
}

}  // namespace

namespace {

// buildRoadmap; `consumed` is `map` when the caller gave it up, else null.
Roadmap buildFrom(const OccupancyGrid& map, OccupancyGrid* consumed, const RoadmapOptions& options,
                  RoadmapStats* stats, const BuildProgress& progress,
                  const TileCoverer& cover_tiles) {
  checkOptions(map, options);
  const StageReporter report{progress};
  const auto t_start = Clock::now();
  RoadmapStats local;
  RoadmapStats& s = stats ? *stats : local;
  s = RoadmapStats{};
  OccupancyGrid grid = preparedGrid(map, consumed, options, s, report);
  RoadmapContent content = contentOf(grid, options);
  coverAndConnect(grid, options, content, s, report, cover_tiles);
  return finishRoadmap(std::move(content), std::move(grid), options, s, report, t_start);
}

}  // namespace

Roadmap buildRoadmap(const OccupancyGrid& map, const RoadmapOptions& options, RoadmapStats* stats,
                     const BuildProgress& progress, const TileCoverer& cover_tiles) {
  return buildFrom(map, nullptr, options, stats, progress, cover_tiles);
}

Roadmap buildRoadmap(OccupancyGrid&& map, const RoadmapOptions& options, RoadmapStats* stats,
                     const BuildProgress& progress, const TileCoverer& cover_tiles) {
  return buildFrom(map, &map, options, stats, progress, cover_tiles);
}

namespace {

// Why the tiles of `old` cannot be reused for `content` (the new roadmap's map and options),
// or empty.
std::string reuseRefusal(const RoadmapContent& old, const RoadmapContent& content) {
  if (!old.cover) return "it does not record its cover options";
  if (!old.graph || !old.bridge_regions) {
    return "it does not record its graph options and bridges (a file before version 6)";
  }
  // Another version of the program may grow other regions from the same occupancy.
  const std::string writer = std::string("voxroad ") + kVersion;
  if (!old.writer.empty() && old.writer != writer) {
    return "it was written by " + old.writer + ", this is " + writer;
  }
  if (!(old.map.frame == content.map.frame)) return "its map has another size, voxel or corner";
  if (old.cubic_tiles) return "its tiles were cubes (a file before version 8)";
  const CoverOptions &a = *old.cover, &b = *content.cover;
  if (a.tile_voxels != b.tile_voxels) {
    return "it was covered in tiles of " + std::to_string(a.tile_voxels) +
           " voxels, this build uses " + std::to_string(b.tile_voxels);
  }
  if (!a.sameResultAs(b)) return "it was covered with other cover or decomposition options";
  if (old.graph->min_overlap_radius_m != content.graph->min_overlap_radius_m) {
    return "its edges were confirmed with another min_overlap_radius_m";
  }
  if (old.graph->contact_edges != content.graph->contact_edges) {
    return old.graph->contact_edges
               ? "it has contact edges, this build has none"
               : "it has no contact edges (built with --no-contact-edges, or a file before "
                 "version 7)";
  }
  return {};
}

// Why the cover regions of `old` are not in the order a build of `layout` makes (Z-order of
// their boxes, ties in tile order, seeds in the map), or empty: then a kept region's edges map
// to edges (u < v) of the new roadmap.
std::string orderRefusal(const RoadmapContent& old, std::size_t cover_regions,
                         const TileLayout& layout) {
  for (std::size_t r = 0; r < cover_regions; ++r) {
    const Region& region = old.regions[r];
    if (!old.map.frame.inside(region.seed) || !region.box.contains(region.seed)) {
      return "its region " + std::to_string(r) + " has a seed outside its box or the map";
    }
    if (r == 0) continue;
    const Region& before = old.regions[r - 1];
    const std::uint64_t k0 = mortonKey(before.box), k1 = mortonKey(region.box);
    if (k1 < k0 || (k1 == k0 && layout.tileOf(region.seed) < layout.tileOf(before.seed))) {
      return "its regions are not in the order of a build (region " + std::to_string(r) + ")";
    }
  }
  return {};
}

// Flags of the tiles whose window holds a voxel whose occupancy differs between `old` and `bits`.
std::vector<std::uint8_t> changedTiles(const TileLayout& layout, const VoxelFrame& frame,
                                       const std::vector<std::uint64_t>& old,
                                       const std::vector<std::uint64_t>& bits) {
  std::vector<std::uint8_t> changed(static_cast<std::size_t>(layout.count()), 0);
  for (std::size_t w = 0; w < bits.size(); ++w) {
    for (std::uint64_t diff = old[w] ^ bits[w]; diff != 0; diff &= diff - 1) {
      const std::size_t linear = 64 * w + static_cast<std::size_t>(__builtin_ctzll(diff));
      layout.forEachWindowHolding(frame.voxelOfIndex(linear),
                                  [&](int t) { changed[static_cast<std::size_t>(t)] = 1; });
    }
  }
  return changed;
}

}  // namespace

Roadmap updateRoadmap(RoadmapContent old, const OccupancyGrid& map, const RoadmapOptions& options,
                      RoadmapStats* stats, UpdateStats* update, const BuildProgress& progress) {
  checkOptions(map, options);
  Roadmap::checkContent(old);
  if (!old.regions.empty() && old.regions.front().voxels.empty()) {
    throwInputError("updateRoadmap: the old roadmap was loaded without its grids");
  }
  const StageReporter report{progress};
  const auto t_start = Clock::now();
  RoadmapStats local;
  RoadmapStats& s = stats ? *stats : local;
  s = RoadmapStats{};
  UpdateStats local_update;
  UpdateStats& u = update ? *update : local_update;
  u = UpdateStats{};
  OccupancyGrid grid = preparedGrid(map, nullptr, options, s, report);
  RoadmapContent content = contentOf(grid, options);
  const TileLayout layout(options.cover, grid.frame().dims());
  u.tiles = layout.count();
  u.full_rebuild_reason = reuseRefusal(old, content);
  if (u.full_rebuild_reason.empty()) {
    u.full_rebuild_reason = orderRefusal(old, old.regions.size() - *old.bridge_regions, layout);
  }
  if (!u.full_rebuild_reason.empty()) {
    for (int t = 0; t < layout.count(); ++t)
      u.rebuilt_tiles.push_back(t);
    coverAndConnect(grid, options, content, s, report, {});
    return finishRoadmap(std::move(content), std::move(grid), options, s, report, t_start);
  }

  auto t0 = Clock::now();
  report(BuildStage::kCover, 0.0);
  const std::vector<std::uint8_t> changed =
      changedTiles(layout, grid.frame(), old.occupancy_bits, content.occupancy_bits);
  const std::size_t old_cover = old.regions.size() - *old.bridge_regions;
  std::vector<std::vector<std::uint32_t>> old_of_tile(static_cast<std::size_t>(layout.count()));
  for (std::size_t r = 0; r < old_cover; ++r) {
    const Region& region = old.regions[r];
    const auto t = static_cast<std::size_t>(layout.tileOf(region.seed));
    if (!changed[t]) old_of_tile[t].push_back(static_cast<std::uint32_t>(r));
  }
  for (int t = 0; t < layout.count(); ++t) {
    if (changed[static_cast<std::size_t>(t)]) u.rebuilt_tiles.push_back(t);
  }
  std::vector<CoverStats> tile_stats;
  std::vector<std::vector<Region>> fresh_of_tile =
      coverTiles(grid, options.cover, layout, u.rebuilt_tiles, &tile_stats,
                 [&report](double f) { report(BuildStage::kCover, std::min(f, 1.0)); });
  // The regions in the order the cover returns them, but for the kept tiles, whose regions come
  // in the order of the old roadmap: the stable Z-order sort then gives the build's order, since
  // two regions of one tile with the same key are in the same order in both.
  std::vector<Region>& regions = content.regions;
  std::vector<std::int64_t> origin;  // the old id of a kept region, -1 for a new one
  for (std::size_t t = 0, rebuilt = 0; t < changed.size(); ++t) {
    if (changed[t]) {
      for (Region& r : fresh_of_tile[rebuilt++]) {
        regions.push_back(std::move(r));
        origin.push_back(-1);
      }
    } else {
      for (const std::uint32_t r : old_of_tile[t]) {
        regions.push_back(std::move(old.regions[r]));
        origin.push_back(r);
      }
    }
  }
  const std::vector<std::size_t> order = sortSpatially(regions);
  std::vector<std::int64_t> new_id(old_cover, -1);
  std::vector<std::uint8_t> fresh(regions.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::int64_t was = origin[order[i]];
    if (was >= 0) {
      new_id[static_cast<std::size_t>(was)] = static_cast<std::int64_t>(i);
      ++u.regions_reused;
    } else {
      fresh[i] = 1;
    }
  }
  CoverStats& c = s.cover;
  c.regions = static_cast<int>(regions.size());
  c.tiles = layout.count();
  c.tile_voxels = layout.tileVoxels();
  c.free_voxels = static_cast<std::int64_t>(grid.countFree());
  c.status = c.free_voxels == 0 ? CoverStatus::kNoFreeSpace : CoverStatus::kComplete;
  for (const CoverStats& t : tile_stats) {
    c.candidates_grown += t.candidates_grown;
    c.regions_pruned += t.regions_pruned;
  }
  for (const Region& r : regions) {
    c.mean_raw_constraints += r.rawConstraints();
    c.mean_irredundant_constraints += r.irredundantConstraints();
  }
  if (!regions.empty()) {
    c.mean_raw_constraints /= static_cast<double>(regions.size());
    c.mean_irredundant_constraints /= static_cast<double>(regions.size());
  }
  releaseFreeHeap();
  s.cover_ms = msSince(t0);
  c.cover_ms = s.cover_ms;
  report(BuildStage::kCover, 1.0);

  t0 = Clock::now();
  report(BuildStage::kGraph, 0.0);
  std::vector<RegionEdgeRecord>& edges = content.edges;
  edges = confirmedEdgesTouching(grid, regions, fresh, options.graph, &s.graph);
  std::int64_t contacts_reused = 0;
  for (RegionEdgeRecord e : old.edges) {
    if (e.v >= old_cover) continue;  // a bridge's
    const std::int64_t a = new_id[e.u], b = new_id[e.v];
    if (a < 0 || b < 0) continue;
    VOXROAD_ASSERT(a < b, "kept regions keep their order");
    e.u = static_cast<std::uint32_t>(a);
    e.v = static_cast<std::uint32_t>(b);
    edges.push_back(e);
    ++u.edges_reused;
    if (e.edge.isContact()) ++contacts_reused;
  }
  std::sort(edges.begin(), edges.end(), [](const RegionEdgeRecord& x, const RegionEdgeRecord& y) {
    return x.u != y.u ? x.u < y.u : x.v < y.v;
  });
  s.graph.candidate_pairs += u.edges_reused - contacts_reused;
  s.graph.contact_candidates += contacts_reused;
  s.graph.confirmed_edges += u.edges_reused;
  s.graph.contact_edges += contacts_reused;
  s.graph_ms = msSince(t0);
  return finishRoadmap(std::move(content), std::move(grid), options, s, report, t_start);
}

Roadmap updateRoadmap(const Roadmap& old, const OccupancyGrid& map, const RoadmapOptions& options,
                      RoadmapStats* stats, UpdateStats* update, const BuildProgress& progress) {
  if (!old.hasGrids()) {
    throwInputError("updateRoadmap: the old roadmap was loaded without its grids");
  }
  return updateRoadmap(old.content(), map, options, stats, update, progress);
}

}  // namespace voxroad
