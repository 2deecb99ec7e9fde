#include "voxroad/plan/roadmap_query.hpp"

#include "roadmap/roadmap_text.hpp"

#include <cmath>
#include <limits>
#include <memory>

#include "plan/query_engine.hpp"
#include "plan/query_run.hpp"
#include "voxroad/error.hpp"

namespace voxroad {

void PlannerOptions::validate() const {
  if (!(std::isfinite(time_limit_s) && time_limit_s > 0.0))
    throwInputError("planner option time_limit_s: expected a finite value > 0, got ", time_limit_s);
  if (alternatives < 0)
    throwInputError("planner option alternatives: expected >= 0, got ", alternatives);
  if (!(std::isfinite(heuristic_weight) && heuristic_weight >= 1.0))
    throwInputError("planner option heuristic_weight: expected a finite value >= 1, got ",
                    heuristic_weight);
  if (!(std::isfinite(refine_tolerance_m) && refine_tolerance_m > 0.0))
    throwInputError("planner option refine_tolerance_m: expected a finite value > 0, got ",
                    refine_tolerance_m);
  if (refine_max_sweeps < 1)
    throwInputError("planner option refine_max_sweeps: expected >= 1, got ", refine_max_sweeps);
  if (!(std::isfinite(locate_tolerance_m) && locate_tolerance_m >= 0.0))
    throwInputError("planner option locate_tolerance_m: expected a finite value >= 0, got ",
                    locate_tolerance_m);
}

const char* toString(PlanStatus status) {
  switch (status) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kStartOutside:
      return "start outside the map";
    case PlanStatus::kGoalOutside:
      return "goal outside the map";
    case PlanStatus::kStartOccupied:
      return "start occupied";
    case PlanStatus::kGoalOccupied:
      return "goal occupied";
    case PlanStatus::kStartNotCovered:
      return "start not covered by any region";
    case PlanStatus::kGoalNotCovered:
      return "goal not covered by any region";
    case PlanStatus::kUnreachable:
      return "goal unreachable";
    case PlanStatus::kTimeout:
      return "timeout";
    case PlanStatus::kValidationFailed:
      return "validation failed";
  }
  return "unknown";
}

struct RoadmapQuery::Impl : QueryEngine {
  using QueryEngine::QueryEngine;
};

namespace {

// The roadmap, checked before any member is built from it.
const Roadmap& queryableRoadmap(const Roadmap& roadmap) {
  if (!roadmap.canFindGrids()) {
    throwInputError(
        "roadmap query: the roadmap has no grids and keeps no grid blocks of a file (it was made "
        "without them, or loaded without them from a file of version 4 or older); queries need "
        "them");
  }
  return roadmap;
}

}  // namespace

RoadmapQuery::RoadmapQuery(const Roadmap& roadmap)
    : roadmap_(queryableRoadmap(roadmap)),
      checker_(roadmap),
      impl_(std::make_unique<Impl>(roadmap)) {
  const std::size_t n = roadmap.regions().size();
  std::vector<AlignedBox>& boxes = impl_->boxes;
  boxes.reserve(n);
  const VoxelFrame& frame = roadmap.frame();
  for (const Region& region : roadmap.regions())
    boxes.push_back({frame.minCornerOf(region.box.lo), frame.maxCornerOf(region.box.hi)});
  // Arcs in edge order per region (both directions of each edge), laid out by region.
  std::vector<std::size_t>& arc_begin = impl_->arc_begin;
  arc_begin.assign(n + 1, 0);
  for (auto [it, end] = boost::edges(roadmap.graph()); it != end; ++it) {
    ++arc_begin[boost::source(*it, roadmap.graph()) + 1];
    ++arc_begin[boost::target(*it, roadmap.graph()) + 1];
  }
  for (std::size_t r = 0; r < n; ++r)
    arc_begin[r + 1] += arc_begin[r];
  impl_->arcs.resize(arc_begin[n]);
  impl_->witness.reserve(roadmap.edgeCount());
  impl_->ends.reserve(roadmap.edgeCount());
  std::vector<std::size_t> fill(arc_begin.begin(), arc_begin.end() - 1);
  for (auto [it, end] = boost::edges(roadmap.graph()); it != end; ++it) {
    const int u = static_cast<int>(boost::source(*it, roadmap.graph()));
    const int v = static_cast<int>(boost::target(*it, roadmap.graph()));
    const int e = static_cast<int>(impl_->witness.size());
    impl_->witness.push_back(roadmap.graph()[*it].witness_m);
    impl_->ends.emplace_back(u, v);
    const AlignedBox& bu = boxes[static_cast<std::size_t>(u)];
    const AlignedBox& bv = boxes[static_cast<std::size_t>(v)];
    const Vec3 lo = bu.lo.cwiseMax(bv.lo);
    const Vec3 hi = bu.hi.cwiseMin(bv.hi);
    Eigen::Vector3f lo_f;
    Eigen::Vector3f hi_f;
    for (int k = 0; k < 3; ++k) {
      lo_f[k] = std::nextafter(static_cast<float>(lo[k]), -std::numeric_limits<float>::infinity());
      hi_f[k] = std::nextafter(static_cast<float>(hi[k]), std::numeric_limits<float>::infinity());
    }
    impl_->arcs[fill[static_cast<std::size_t>(u)]++] = {v, e, lo_f, hi_f};
    impl_->arcs[fill[static_cast<std::size_t>(v)]++] = {u, e, lo_f, hi_f};
  }
}

RoadmapQuery::~RoadmapQuery() = default;

PlanResult RoadmapQuery::plan(const Vec3& start, const Vec3& goal, const PlannerOptions& options,
                              const std::function<bool()>& should_stop) const {
  options.validate();
  return QueryRun(*impl_, roadmap_, checker_, start, goal, options, should_stop).run();
}

PlanResult planPath(const Roadmap& roadmap, const Vec3& start, const Vec3& goal,
                    const PlannerOptions& options) {
  options.validate();
  return RoadmapQuery(roadmap).plan(start, goal, options);
}

std::string endFailureMessage(const Roadmap& roadmap, const PlanResult& result, const Vec3& start,
                              const Vec3& goal, const std::string& start_name,
                              const std::string& goal_name) {
  const MapInfo& map = roadmap.map();
  const std::string from = start_name + " " + pointText(map, start);
  const std::string to = goal_name + " " + pointText(map, goal);
  switch (result.status) {
    case PlanStatus::kStartOutside:
      return from + " is outside the map " + mapBoxText(map);
    case PlanStatus::kGoalOutside:
      return to + " is outside the map " + mapBoxText(map);
    case PlanStatus::kStartOccupied:
      return from + " is in an occupied voxel" + robotReachNote(map);
    case PlanStatus::kGoalOccupied:
      return to + " is in an occupied voxel" + robotReachNote(map);
    case PlanStatus::kStartNotCovered:
      return from + " is free but in no region and cannot be joined to one";
    case PlanStatus::kGoalNotCovered:
      return to + " is free but in no region and cannot be joined to one";
    default:
      return "";
  }
}

}  // namespace voxroad
