/// @file
/// Convex-grid expansion: grows one safe convex polytope from a seed voxel.
///
/// Implements the legacy rules of Toumieh & Lambert (JIRS 2022, "Voxel-grid based convex
/// decomposition of 3D space for safe corridor generation") and the shape-aware additions of
/// Toumieh & Floreano ("Shape-aware Safe Corridors Generation using Voxel Grids", the seed
/// paper, Sec. II), rule by rule as written down in docs/convex-grid.md (rules L1-L6, S1-S4),
/// with the reference code's defects corrected so that every polytope is safe: it lies in the
/// union of its own convex grid's free voxel boxes, hence never overlaps an occupied voxel.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include "voxroad/decomp/region.hpp"
#include "voxroad/grid/occupancy_grid.hpp"

namespace voxroad {

/// Which rule set grows the convex grid.
enum class ExpansionMode {
  kLegacy,      ///< the legacy rules L1-L6 only
  kShapeAware,  ///< legacy rules plus the shape-aware checks S1-S4 (the seed paper)
};

/// Parses "legacy" / "shape_aware". @throws InputError naming the value.
ExpansionMode parseExpansionMode(const std::string& name);
const char* toString(ExpansionMode mode);

/// The raw polytope of a region with box `box` and shape `shape` on a map of `frame`: one row
/// per chamfer in edge order, then the six faces of the box in face order, in metres with unit
/// normals. This is how the expansion makes Region::polytope_raw, so the result is the same bit
/// for bit.
HPolytope rawPolytopeOf(const VoxelFrame& frame, const VoxelBox& box, const RegionShape& shape);

/// The axis (0 = x, 1 = y, 2 = z) of face `k` (0 or 1) of box edge `edge` (0 to 11), in the
/// order RegionShape::Chamfer::anchor lists them.
int chamferAxis(int edge, int k);

/// Checks a shape read from a file against the region's box: slopes in [0, 2^20], the face
/// indices 0 or 1, each chamfer's anchor inside the box along both of its axes (the anchor is a
/// voxel of the convex grid).
/// @return the first problem, or an empty string.
std::string shapeProblem(const RegionShape& shape, const VoxelBox& box);

/// Options of one expansion. Defaults are the seed paper's settings.
struct DecompositionOptions {
  ExpansionMode mode = ExpansionMode::kShapeAware;  ///< rule set
  /// n: the total number of face attempts (faces are tried in the order -y, +x, +y, -x, +z, -z,
  /// an attempt is consumed even by a face that can no longer grow). The convex grid is then at
  /// most (2 * floor(n / 6) + 1)^3 voxels. The paper uses 36.
  int max_expansions = 36;
  /// Remove redundant rows (Region::polytope); when false Region::polytope = polytope_raw.
  bool remove_redundant = true;
  /// Compute the Chebyshev centre and radius (Region::interior_point_m); when false the seed
  /// voxel's centre is reported with radius 0.
  bool compute_interior_point = true;

  /// @throws InputError naming the first invalid field and its value.
  void validate() const;
};

/// Why a face attempt ended the way it did (convex_grid.md Part A.3): soft rejections leave the
/// face active, hard rejections stop it for good.
enum class AttemptOutcome : int {
  kAccepted = 0,       ///< the layer joined the convex grid
  kFaceInactive,       ///< the face was stopped earlier; the attempt costs nothing
  kNoSeed,             ///< no free cell beyond the face within the permitted rectangle
  kSoftArea,           ///< S1: new layer's area below half of the permitted one
  kSoftFirstCycle,     ///< S2: a corner would be created during the first six attempts
  kSoftSecondCheckE2,  ///< S4 C2/E2: the new corner would vanish in both dry runs
  kHardFirstCheck,     ///< S3: the cells beyond the new corner's side are all empty
  kHardSecondCheckE1,  ///< S4 C1/E1: the dry run of the same face gives a smaller slope
  kHardL2,             ///< L2: a fixed corner shrank faster than its slope
  kHardL3,             ///< L3: a fixed corner missed its step pattern
  kHardL4,             ///< L4: an unconfirmed 45 degree corner shrank by 2 or more
  kHardL6,             ///< L6: an unconfirmed corner of the other face shrank by 2 or more
  kCount
};

/// Counts of attempt outcomes, summed over calls when the same object is reused.
struct ExpansionStats {
  std::array<std::int64_t, static_cast<int>(AttemptOutcome::kCount)> count{};
  std::int64_t& operator[](AttemptOutcome o) { return count[static_cast<int>(o)]; }
  std::int64_t operator[](AttemptOutcome o) const { return count[static_cast<int>(o)]; }
};

/// Reusable working memory of growRegion (no per-call whole-grid allocation or copy). One per
/// thread; it adapts itself to the grid it is used with.
class ConvexGridScratch {
 public:
  ConvexGridScratch();
  ~ConvexGridScratch();
  ConvexGridScratch(ConvexGridScratch&&) noexcept;
  ConvexGridScratch& operator=(ConvexGridScratch&&) noexcept;

  struct Impl;

 private:
  friend Region growRegion(const OccupancyGrid& grid, const Voxel& seed,
                           const DecompositionOptions& options, ConvexGridScratch& scratch,
                           ExpansionStats* stats);
  std::unique_ptr<Impl> impl_;
};

/// Grows a region from `seed` on `grid` (which is not modified).
/// @throws InputError if the seed is outside the map or occupied, or the options are invalid.
[[nodiscard]] Region growRegion(const OccupancyGrid& grid, const Voxel& seed,
                                const DecompositionOptions& options, ConvexGridScratch& scratch,
                                ExpansionStats* stats = nullptr);

/// Convenience overload with its own scratch (slower when called repeatedly).
[[nodiscard]] Region growRegion(const OccupancyGrid& grid, const Voxel& seed,
                                const DecompositionOptions& options = {});

}  // namespace voxroad
