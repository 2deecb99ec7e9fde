#include "voxroad/plan/region_corridor.hpp"

#include <algorithm>
#include <cstdint>

#include "voxroad/error.hpp"

namespace voxroad {
namespace {

// Local indices of the corridor regions whose polytope contains p.
std::vector<int> regionsContaining(const Roadmap& roadmap, const RegionCorridor& corridor,
                                   const Vec3& p, double tol_m) {
  std::vector<int> local;
  for (const int id : roadmap.locate(p, tol_m)) {
    const int i = corridor.localIndexOf(id);
    if (i >= 0) local.push_back(i);
  }
  return local;
}

}  // namespace

std::vector<std::array<int, 2>> RegionCorridor::directedEdges() const {
  std::vector<std::array<int, 2>> directed;
  directed.reserve(2 * edges.size());
  for (const auto& e : edges) {
    directed.push_back(e);
    directed.push_back({e[1], e[0]});
  }
  std::sort(directed.begin(), directed.end());
  return directed;
}

int RegionCorridor::localIndexOf(int region) const {
  const auto it = std::lower_bound(regions.begin(), regions.end(), region);
  return it != regions.end() && *it == region ? static_cast<int>(it - regions.begin()) : -1;
}

RegionCorridor corridorAround(const Roadmap& roadmap, const std::vector<int>& path_regions,
                              int hops, const Vec3* start_m, const Vec3* goal_m, double tol_m) {
  if (hops < 0) throwInputError("corridor hops: must be >= 0, got ", hops);
  const int n = static_cast<int>(roadmap.regionCount());
  const RegionGraph& g = roadmap.graph();
  // Breadth-first from every path region at once: hop[r] is r's distance from the path.
  std::vector<int> hop(static_cast<std::size_t>(n), -1);
  std::vector<int> frontier;
  for (const int r : path_regions) {
    if (r == -1) continue;
    if (r < 0 || r >= n) {
      throwInputError("corridor: region ", r, " is not in the roadmap (", n, " regions)");
    }
    if (hop[static_cast<std::size_t>(r)] < 0) {
      hop[static_cast<std::size_t>(r)] = 0;
      frontier.push_back(r);
    }
  }
  std::vector<int> reached = frontier;
  for (int level = 1; level <= hops && !frontier.empty(); ++level) {
    std::vector<int> next;
    for (const int r : frontier) {
      for (auto [it, end] = boost::adjacent_vertices(static_cast<std::size_t>(r), g); it != end;
           ++it) {
        const auto v = static_cast<std::size_t>(*it);
        if (hop[v] >= 0) continue;
        hop[v] = level;
        next.push_back(static_cast<int>(v));
      }
    }
    reached.insert(reached.end(), next.begin(), next.end());
    frontier = std::move(next);
  }
  RegionCorridor corridor;
  corridor.regions = std::move(reached);
  std::sort(corridor.regions.begin(), corridor.regions.end());
  corridor.hops.reserve(corridor.regions.size());
  for (const int r : corridor.regions)
    corridor.hops.push_back(hop[static_cast<std::size_t>(r)]);
  for (std::size_t i = 0; i < corridor.regions.size(); ++i) {
    const auto u = static_cast<std::size_t>(corridor.regions[i]);
    for (auto [it, end] = boost::adjacent_vertices(u, g); it != end; ++it) {
      const auto v = static_cast<std::size_t>(*it);
      if (v <= u || hop[v] < 0) continue;
      corridor.edges.push_back({static_cast<int>(i), corridor.localIndexOf(static_cast<int>(v))});
    }
  }
  std::sort(corridor.edges.begin(), corridor.edges.end());
  if (start_m) {
    corridor.start_m = *start_m;
    corridor.start_regions = regionsContaining(roadmap, corridor, *start_m, tol_m);
  }
  if (goal_m) {
    corridor.goal_m = *goal_m;
    corridor.goal_regions = regionsContaining(roadmap, corridor, *goal_m, tol_m);
  }
  return corridor;
}

RegionCorridor corridorOfPlan(const Roadmap& roadmap, const PlanResult& result, int hops) {
  if (result.status != PlanStatus::kSolved) {
    throwInputError("corridor: the plan has no path (", toString(result.status), ")");
  }
  const std::vector<Vec3>& w = result.region_path;
  const std::vector<int>& r = result.region_path_regions;
  VOXROAD_ASSERT(w.size() >= 2 && r.size() + 1 == w.size(), "a solved plan's segments");
  // An end joined by a segment outside every region: the segment's other end is in a region.
  const Vec3& start = r.front() >= 0 || w.size() == 2 ? w.front() : w[1];
  const Vec3& goal = r.back() >= 0 || w.size() == 2 ? w.back() : w[w.size() - 2];
  // The path's own points lie in its regions to within the refinement's rounding.
  constexpr double kPathTolM = 1e-7;
  return corridorAround(roadmap, r, hops, &start, &goal, kPathTolM);
}

}  // namespace voxroad
