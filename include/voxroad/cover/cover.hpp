/// @file
/// Full free-space cover: a set of safe convex regions whose convex grids contain every free
/// voxel, and whose polytopes contain (nearly) every free voxel centre, with few regions.
///
/// Algorithm (docs/cover.md): free voxels are visited in a fixed seeding order (largest
/// clearance first by default); a voxel whose centre no accepted polytope contains yet, and
/// which has not been a seed, becomes the seed of a new region grown on the unmodified map
/// (regions may overlap). Every free voxel is therefore either centre-covered or a seed (its own
/// grid contains it), so grid coverage is always 100 %. A greedy set cover then keeps a subset
/// of these regions that still grid-covers every free voxel and keeps the covered centres.
#pragma once

#include <algorithm>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "voxroad/decomp/convex_grid.hpp"
#include "voxroad/decomp/region.hpp"
#include "voxroad/grid/occupancy_bits.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Order in which free voxels are tried as seeds.
enum class SeedingStrategy {
  kMaxClearance,  ///< largest distance to the nearest obstacle first, ties by linear index
  kScanOrder,     ///< linear index order
};

/// Parses "max_clearance" / "scan_order". @throws InputError naming the value.
SeedingStrategy parseSeedingStrategy(const std::string& name);
const char* toString(SeedingStrategy strategy);

/// Options of coverFreeSpace.
struct CoverOptions {
  /// Options of each region's expansion. Default: shape-aware rules, n = 60, the best trade of
  /// region count against time on the forest maps (docs/cover.md). remove_redundant and
  /// compute_interior_point are honoured for the returned regions (computed for the selected
  /// regions only).
  DecompositionOptions decomposition = defaultDecomposition();
  SeedingStrategy seeding = SeedingStrategy::kMaxClearance;  ///< seed order
  /// Select a small subset of the grown regions (greedy set cover, then reverse deletion; see
  /// docs/cover.md) instead of returning every accepted region. Keeps 100 % grid coverage and,
  /// with centre_coverage_goal = 1, exactly the same covered centres.
  bool prune_redundant = true;
  /// Also grow a legacy-rule region (n = legacy_max_expansions) from every accepted seed and
  /// let the selection choose among both kinds. Legacy polytopes contain many of the centres
  /// that shape-aware chamfers cut off (docs/cover.md).
  bool legacy_candidates = false;
  int legacy_max_expansions = 36;  ///< n of the legacy candidates
  /// Fraction of the free voxel centres the selection must keep inside the returned polytopes
  /// (capped at what the grown candidates reach); 1 keeps every centre any candidate contains.
  /// Below 1 the selection may drop regions that only add centres. Grid coverage stays 100 %
  /// regardless. Only used when prune_redundant is set. The default trades a few centres for
  /// noticeably fewer regions; maps with diagonal walls pay more regions for the same goal
  /// (docs/cover.md, docs/benchmarks.md §4).
  double centre_coverage_goal = 0.997;
  /// Centre repair: when the seeding walk ends, the free voxels whose centre no grown polytope
  /// contains are seeds whose own region's edge chamfers (from later attempts) cut it off. Each
  /// seeds one more candidate with only `centre_repair_expansions` attempts, which is chamfered
  /// less and contains it (else the attempts are halved, down to the voxel's own box). Every centre
  /// is then inside some candidate; the selection keeps what `centre_coverage_goal` asks for.
  /// More centres and volume, fewer edges, at the same cover time (docs/cover.md).
  bool centre_repair = true;
  /// Attempts of a repair candidate (at most decomposition.max_expansions - 1 are used).
  int centre_repair_expansions = 8;
  /// Worker threads for growing candidate regions; 0 = all hardware threads. The result is
  /// identical for every value: the next open seeds are grown speculatively in batches and
  /// accepted in the sequential order. Default 1: the speculative growths that are wasted make
  /// two threads slower on a 2-core machine (docs/cover.md).
  int threads = 1;
  /// Tiles: each axis of the map is cut into equal parts of at most this many voxels (the
  /// cores, TileLayout), and each core is covered on its own, on the occupancy of the core and a
  /// halo around it, so that its regions depend on nothing else (docs/cover.md, "Tiles"). 0
  /// (default): automatic (resolveTileVoxels): one tile for maps of at most kUntiledMaxVoxels
  /// voxels, else kAutoTileVoxels, or kAutoThinTileVoxels on maps with a side of at most
  /// kAutoThinSideVoxels; a value at least the map's largest side is one tile, the untiled cover.
  /// Tiles are covered on `threads` threads; the result does not depend on the number.
  int tile_voxels = 0;

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;

  /// True if a cover with `other` returns the same regions: every field equal but `threads`
  /// (tile_voxels as given: 0 is the automatic choice, compare resolved sizes for two maps).
  bool sameResultAs(const CoverOptions& other) const;

  static DecompositionOptions defaultDecomposition() {
    DecompositionOptions d;
    d.mode = ExpansionMode::kShapeAware;
    d.max_expansions = 60;
    return d;
  }
};

/// The automatic tiles (CoverOptions::tile_voxels = 0): maps of more voxels than this are tiled
/// with cores of at most kAutoTileVoxels a side,
inline constexpr std::int64_t kUntiledMaxVoxels = std::int64_t{1} << 24;
inline constexpr int kAutoTileVoxels = 256;
/// or of at most kAutoThinTileVoxels if a side of the map is at most kAutoThinSideVoxels (an
/// extruded floor plan, a thin slab): fewer seams, and a window of such a core (at most 408 x 408
/// x 128 voxels with the default halo) holds no more voxels than the window of a core of 256
/// (280^3).
inline constexpr int kAutoThinTileVoxels = 384;
inline constexpr int kAutoThinSideVoxels = 128;

/// The longest core side the cover of a map of `dims` uses with `options`: tile_voxels, or the
/// automatic choice (above); the map's largest side when it is one tile.
int resolveTileVoxels(const CoverOptions& options, const Vec3i& dims);

/// Voxels around a core that its cover reads: a region grown from a seed in the core, with at
/// most `max_expansions` face attempts, lies within this many voxels of the seed, with the cells
/// its rules look at beyond its faces.
int tileHaloVoxels(const CoverOptions& options);

/// The tiles of a cover of a map of `dims` voxels with `options`: each axis of the map is cut
/// into the fewest cores of at most tileVoxels() voxels, of equal length to one voxel, numbered x
/// fastest, then y, then z. A tile's regions are grown from seeds in its core on the occupancy of
/// its window, the core with haloVoxels() around it clipped to the map, and depend on nothing else
/// (docs/cover.md, "Tiles"). One tile (count() = 1) is the untiled cover, its window the whole map.
class TileLayout {
 public:
  /// @throws InputError if the options are invalid, a side of `dims` is not positive or the
  /// options make more than 2^22 tiles.
  TileLayout(const CoverOptions& options, const Vec3i& dims);

  /// The longest a core may be along an axis (resolveTileVoxels).
  int tileVoxels() const { return tile_voxels_; }
  int haloVoxels() const { return halo_voxels_; }
  const Vec3i& dims() const { return dims_; }
  /// Tiles along each axis.
  const Vec3i& tilesPerAxis() const { return tiles_; }
  int count() const { return tiles_.x() * tiles_.y() * tiles_.z(); }
  /// The core of tile `tile` (< count()), in map voxels.
  VoxelBox core(int tile) const;
  /// The window of tile `tile`: its core and the halo, clipped to the map.
  VoxelBox window(int tile) const;
  /// The tile whose core holds voxel `v` (inside the map).
  int tileOf(const Voxel& v) const {
    return alongAxis(0, v.x) + tiles_.x() * (alongAxis(1, v.y) + tiles_.y() * alongAxis(2, v.z));
  }
  /// Calls visit(tile) for every tile whose window holds voxel `v` (inside the map): the tiles
  /// whose occupancy changes when that voxel's does.
  template <class Visit>
  void forEachWindowHolding(const Voxel& v, Visit&& visit) const {
    const int c[3] = {v.x, v.y, v.z};
    int lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = alongAxis(k, std::max(0, c[k] - halo_voxels_));
      hi[k] = alongAxis(k, static_cast<int>(std::min<std::int64_t>(
                               dims_[k] - 1, std::int64_t{c[k]} + halo_voxels_)));
    }
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x)
          visit(x + tiles_.x() * (y + tiles_.y() * z));
  }

  bool operator==(const TileLayout& other) const {
    return dims_ == other.dims_ && tile_voxels_ == other.tile_voxels_ &&
           halo_voxels_ == other.halo_voxels_;
  }

 private:
  // Core i along axis k starts at floor(i * dims_[k] / tiles_[k]).
  int coreStart(int k, int i) const {
    return static_cast<int>(std::int64_t{i} * dims_[k] / tiles_[k]);
  }
  // The core along axis k that holds coordinate c (in [0, dims_[k])).
  int alongAxis(int k, int c) const {
    return static_cast<int>(((std::int64_t{c} + 1) * tiles_[k] - 1) / dims_[k]);
  }

  Vec3i dims_;
  Vec3i tiles_;
  int tile_voxels_ = 0;
  int halo_voxels_ = 0;
};

/// Outcome of a cover.
enum class CoverStatus {
  kComplete,     ///< every free voxel is in at least one region's convex grid
  kNoFreeSpace,  ///< the map has no free voxel; no region
};

const char* toString(CoverStatus status);

/// Figures of one cover (over the returned regions).
struct CoverStats {
  CoverStatus status = CoverStatus::kNoFreeSpace;
  int regions = 0;               ///< regions returned
  int candidates_grown = 0;      ///< regions grown, incl. unselected and speculative
  int regions_pruned = 0;        ///< accepted regions the selection dropped
  std::int64_t free_voxels = 0;  ///< free voxels of the map
  double grid_coverage = 0.0;    ///< fraction of free voxels in some region's convex grid
  /// Fraction of free voxel centres inside some polytope (tiled: each tile counts the centres
  /// of its core inside its own regions, a lower bound)
  double centre_coverage = 0.0;
  /// Regions (in output order) needed to reach 50, 80, 90, 95, 99, 100 % grid coverage; -1 if
  /// that fraction is never reached.
  std::vector<int> regions_at_grid_coverage;
  double mean_raw_constraints = 0.0;          ///< mean polytope_raw rows
  double mean_irredundant_constraints = 0.0;  ///< mean polytope rows
  double cover_ms = 0.0;                      ///< wall time of coverFreeSpace
  int tiles = 1;                              ///< tiles covered (1: untiled)
  int tile_voxels = 0;                        ///< longest core side (resolveTileVoxels)
};

/// The grid-coverage fractions of CoverStats::regions_at_grid_coverage.
inline const std::vector<double>& coverCurveFractions() {
  static const std::vector<double> fractions{0.5, 0.8, 0.9, 0.95, 0.99, 1.0};
  return fractions;
}

/// The regions of the tiles `tiles` (distinct) of `layout`, which must be TileLayout(options,
/// grid.dims()): element i holds those that coverFreeSpace returns for tile tiles[i], in its
/// order. The tiles are covered one per thread on options.threads threads (one tile alone, the
/// untiled cover, on all of them); the result does not depend on the number. `stats`, when set,
/// receives each tile's figures (over its core). `progress` as coverFreeSpace's.
/// @throws InputError as coverFreeSpace, or if the layout is not that of the grid and options
/// or a tile is not one of its tiles.
[[nodiscard]] std::vector<std::vector<Region>> coverTiles(
    const OccupancyGrid& grid, const CoverOptions& options, const TileLayout& layout,
    const std::vector<int>& tiles, std::vector<CoverStats>* stats = nullptr,
    const std::function<void(double)>& progress = {});

/// coverTiles on a map held as bits (a distributed build's worker holds the whole map so, an
/// eighth of the grid, and makes the grid of one tile's window at a time): the same regions and
/// figures as coverTiles on the grid of those bits.
[[nodiscard]] std::vector<std::vector<Region>> coverTiles(
    const OccupancyBits& map, const CoverOptions& options, const TileLayout& layout,
    const std::vector<int>& tiles, std::vector<CoverStats>* stats = nullptr,
    const std::function<void(double)>& progress = {});

/// Positions in `tiles` (tiles of `layout`, TileLayout of grid's dims) ordered by the free voxels
/// of each tile's core, most first, ties by position: the order coverTiles starts them in, and a
/// distributed build hands them out in, so that the last to start are small.
std::vector<std::size_t> largestTilesFirst(const OccupancyGrid& grid, const TileLayout& layout,
                                           const std::vector<int>& tiles);

/// What covers the tiles of a cover: coverTiles, or a function that returns exactly what
/// coverTiles returns for the same arguments (regions and the figures `stats` needs:
/// free_voxels, candidates_grown, regions_pruned, centre_coverage of each tile), computed
/// elsewhere: on other processes of a distributed build (apps/voxroad_mpi, docs/distributed.md).
using TileCoverer = std::function<std::vector<std::vector<Region>>(
    const OccupancyGrid& grid, const CoverOptions& options, const TileLayout& layout,
    const std::vector<int>& tiles, std::vector<CoverStats>* stats,
    const std::function<void(double)>& progress)>;

/// Covers the free space of `grid` (see file comment). Regions are returned in selection order
/// (seeding order when prune_redundant is off);
/// the result depends only on the map and the options (not on `threads`). `progress`, when
/// set, is called from the calling thread with a fraction in [0, 1] (ending with 1). The tiles
/// of a tiled cover are covered by `cover_tiles` when set, else by coverTiles (an untiled cover
/// always by coverTiles); the result is the same.
/// @throws InputError if the options are invalid or the grid has 2^32 voxels or more.
[[nodiscard]] std::vector<Region> coverFreeSpace(const OccupancyGrid& grid,
                                                 const CoverOptions& options = {},
                                                 CoverStats* stats = nullptr,
                                                 const std::function<void(double)>& progress = {},
                                                 const TileCoverer& cover_tiles = {});

}  // namespace voxroad
