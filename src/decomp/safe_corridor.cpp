#include "voxroad/decomp/safe_corridor.hpp"

#include <chrono>
#include <cmath>
#include <unordered_set>

#include "voxroad/error.hpp"
#include "voxroad/grid/distance_transform.hpp"
#include "voxroad/grid/voxel_astar.hpp"

namespace voxroad {

void CorridorOptions::validate() const {
  decomposition.validate();
  if (!(sample_step_fraction > 0.0) || !std::isfinite(sample_step_fraction)) {
    throwInputError("CorridorOptions.sample_step_fraction: must be positive and finite, got ",
                    sample_step_fraction);
  }
}

namespace {
// Samples are tested without tolerance, like the reference's A x - b <= 0.
constexpr double kSampleInsideTolerance = 0.0;

bool insideAny(const std::vector<Region>& regions, const Vec3& p) {
  // Newest first: consecutive samples are usually in the region seeded last.
  for (auto it = regions.rbegin(); it != regions.rend(); ++it) {
    if (it->polytope_raw.contains(p, kSampleInsideTolerance)) return true;
  }
  return false;
}
}  // namespace

SafeCorridor buildSafeCorridor(const OccupancyGrid& grid, const std::vector<Vec3>& path_m,
                               const CorridorOptions& options, ConvexGridScratch& scratch) {
  options.validate();
  if (path_m.size() < 2) {
    throwInputError("buildSafeCorridor: the path needs at least 2 points, got ", path_m.size());
  }
  SafeCorridor corridor;
  const double step_m = options.sample_step_fraction * grid.resolutionM();
  std::unordered_set<std::size_t> used;
  std::optional<Vec3> previous;
  auto visit = [&](const Vec3& p) {
    if (!insideAny(corridor.regions, p)) {
      const Vec3 seed_point = previous ? *previous : p;
      const Voxel seed = grid.voxelOf(seed_point);
      if (!grid.inside(seed)) {
        throwInputError("buildSafeCorridor: path point (", seed_point.x(), ", ", seed_point.y(),
                        ", ", seed_point.z(), ") is outside the map");
      }
      if (grid.isFree(seed) && used.insert(grid.linearIndex(seed)).second) {
        const auto t0 = std::chrono::steady_clock::now();
        corridor.regions.push_back(
            growRegion(grid, seed, options.decomposition, scratch, &corridor.stats));
        corridor.decomposition_time_s +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      }
    }
    previous = p;
  };
  for (std::size_t i = 0; i + 1 < path_m.size(); ++i) {
    const Vec3 delta = path_m[i + 1] - path_m[i];
    const double length = delta.norm();
    if (length == 0.0) continue;  // a repeated waypoint adds no samples
    const Vec3 unit = delta / length;
    for (double t = 0.0; t < length; t += step_m)
      visit(path_m[i] + t * unit);
  }
  if (!previous) visit(path_m.front());  // a path of one repeated point
  return corridor;
}

std::optional<std::vector<Vec3>> planCorridorPath(const OccupancyGrid& grid, const Vec3& start_m,
                                                  const Vec3& goal_m) {
  const Voxel start = grid.voxelOf(start_m);
  const Voxel goal = grid.voxelOf(goal_m);
  if (!grid.inside(start)) {
    throwInputError("corridor start (", start_m.x(), ", ", start_m.y(), ", ", start_m.z(),
                    ") is outside the map");
  }
  if (!grid.inside(goal)) {
    throwInputError("corridor goal (", goal_m.x(), ", ", goal_m.y(), ", ", goal_m.z(),
                    ") is outside the map");
  }
  const OccupancyGrid inflated = inflateVoxels26(grid, 1);
  const std::optional<VoxelPath> path = voxelAStar(inflated, start, goal);
  if (!path) return std::nullopt;
  std::vector<Vec3> out;
  out.reserve(path->voxels.size() + 2);
  out.push_back(start_m);
  for (const Voxel& v : path->voxels)
    out.push_back(grid.centreOf(v));
  out.push_back(goal_m);
  return out;
}

}  // namespace voxroad
