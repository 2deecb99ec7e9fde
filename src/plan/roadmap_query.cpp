#include "voxroad/plan/roadmap_query.hpp"

#include "roadmap/roadmap_text.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "internal/float_steps.hpp"
#include "plan/query_engine.hpp"
#include "plan/query_run.hpp"
#include "voxroad/error.hpp"

namespace voxroad {

void PlannerOptions::validate() const {
  if (!(std::isfinite(time_limit_s) && time_limit_s > 0.0))
    throwInputError("planner option time_limit_s: expected a finite value > 0, got ", time_limit_s);
  if (alternatives < 0)
    throwInputError("planner option alternatives: expected >= 0, got ", alternatives);
  if (short_search_expansions < 0) {
    throwInputError("planner option short_search_expansions: expected >= 0, got ",
                    short_search_expansions);
  }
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

// The options, checked against the roadmap.
const QueryEngineOptions& checkedEngineOptions(const Roadmap& roadmap,
                                               const QueryEngineOptions& options) {
  options.validate();
  if (options.height_band_m) {
    const auto [lo, hi] = *options.height_band_m;
    if (roadmap.isPlanar()) {
      throwInputError("query option height_band_m: the roadmap is 2D (its paths lie in its layer)");
    }
    const double z0 = roadmap.frame().cornerM().z();
    const double z1 = roadmap.frame().maxCornerM().z();
    if (!(lo < z1 && hi > z0)) {
      throwInputError("query option height_band_m: [", lo, ", ", hi, "] misses the map's z range [",
                      z0, ", ", z1, "] m");
    }
  }
  return options;
}

// The height band's two rows, z <= z_hi and -z <= -z_lo (none without a band).
std::vector<Eigen::Vector4d> bandRows(const QueryEngineOptions& options) {
  if (!options.height_band_m) return {};
  const auto [lo, hi] = *options.height_band_m;
  return {Eigen::Vector4d(0, 0, 1, hi), Eigen::Vector4d(0, 0, -1, -lo)};
}

// A point of regions u and v inside the band: the edge's witness moved to the band's nearest
// height when both cut regions hold it, otherwise the Chebyshev centre of the cut
// intersection, or the centre of a disc of their shared facet patch in the band (a contact);
// none when the cut regions do not meet.
std::optional<Vec3> bandWitness(const QueryEngine& engine, const Roadmap& roadmap, int u, int v,
                                const std::array<double, 2>& band, const Vec3& witness) {
  Vec3 w = witness;
  w.z() = std::clamp(w.z(), band[0], band[1]);
  if (engine.packed.of(u).contains(w) && engine.packed.of(v).contains(w)) return w;
  const HPolytope cut = cutToBand(roadmap.regions()[static_cast<std::size_t>(u)].polytope, band);
  const HPolytope& other = roadmap.regions()[static_cast<std::size_t>(v)].polytope;
  std::optional<Witness> meet = cut.intersects(other, kGeometryTolerance);
  if (!meet) meet = cut.touches(other);
  if (!meet) return std::nullopt;
  return meet->point;
}

}  // namespace

void QueryEngineOptions::validate() const {
  if (!height_band_m) return;
  const auto [lo, hi] = *height_band_m;
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) {
    throwInputError("query option height_band_m: expected finite z_lo < z_hi, got [", lo, ", ", hi,
                    "]");
  }
}

RoadmapQuery::RoadmapQuery(const Roadmap& roadmap, const QueryEngineOptions& options)
    : roadmap_(queryableRoadmap(roadmap)),
      checker_(roadmap),
      options_(checkedEngineOptions(roadmap, options)),
      impl_(std::make_unique<Impl>(roadmap, bandRows(options_))) {
  const std::size_t n = roadmap.regions().size();
  std::vector<AlignedBox>& boxes = impl_->boxes;
  boxes.reserve(n);
  const VoxelFrame& frame = roadmap.frame();
  for (const Region& region : roadmap.regions()) {
    AlignedBox box{frame.minCornerOf(region.box.lo), frame.maxCornerOf(region.box.hi)};
    if (options_.height_band_m) {
      box.lo.z() = std::max(box.lo.z(), (*options_.height_band_m)[0]);
      box.hi.z() = std::min(box.hi.z(), (*options_.height_band_m)[1]);
    }
    boxes.push_back(box);
  }
  // The edges the search uses, with their transition points: all, or those whose regions still
  // meet inside the height band.
  std::vector<std::pair<int, int>> ends;
  std::vector<Vec3> witnesses;
  ends.reserve(roadmap.edgeCount());
  witnesses.reserve(roadmap.edgeCount());
  for (auto [it, end] = boost::edges(roadmap.graph()); it != end; ++it) {
    const int u = static_cast<int>(boost::source(*it, roadmap.graph()));
    const int v = static_cast<int>(boost::target(*it, roadmap.graph()));
    const std::optional<Vec3> w = options_.height_band_m
                                      ? bandWitness(*impl_, roadmap, u, v, *options_.height_band_m,
                                                    roadmap.graph()[*it].witness_m)
                                      : std::optional<Vec3>(roadmap.graph()[*it].witness_m);
    if (!w) continue;
    ends.emplace_back(u, v);
    witnesses.push_back(*w);
  }
  // Arcs in edge order per region (both directions of each edge), laid out by region.
  std::vector<std::size_t>& arc_begin = impl_->arc_begin;
  arc_begin.assign(n + 1, 0);
  for (const auto& [u, v] : ends) {
    ++arc_begin[static_cast<std::size_t>(u) + 1];
    ++arc_begin[static_cast<std::size_t>(v) + 1];
  }
  for (std::size_t r = 0; r < n; ++r)
    arc_begin[r + 1] += arc_begin[r];
  impl_->arcs.resize(arc_begin[n]);
  std::vector<std::size_t> fill(arc_begin.begin(), arc_begin.end() - 1);
  for (std::size_t k = 0; k < ends.size(); ++k) {
    const auto [u, v] = ends[k];
    const int e = static_cast<int>(k);
    const AlignedBox& bu = boxes[static_cast<std::size_t>(u)];
    const AlignedBox& bv = boxes[static_cast<std::size_t>(v)];
    const Vec3 lo = bu.lo.cwiseMax(bv.lo);
    const Vec3 hi = bu.hi.cwiseMin(bv.hi);
    Eigen::Vector3f lo_f;
    Eigen::Vector3f hi_f;
    for (int k3 = 0; k3 < 3; ++k3) {
      lo_f[k3] = floatBelow(static_cast<float>(lo[k3]));
      hi_f[k3] = floatAbove(static_cast<float>(hi[k3]));
    }
    impl_->arcs[fill[static_cast<std::size_t>(u)]++] = {v, e, lo_f, hi_f};
    impl_->arcs[fill[static_cast<std::size_t>(v)]++] = {u, e, lo_f, hi_f};
  }
  impl_->witness = std::move(witnesses);
  impl_->ends = std::move(ends);
  impl_->height_band_m = options_.height_band_m;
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

namespace {

// True for the message of an end that the height band leaves out ("start is outside the height
// band ...").
bool inBandMessage(const PlanResult& result, const std::string& end) {
  return result.message.rfind(end + " is ", 0) == 0 &&
         result.message.find("height band") != std::string::npos;
}

}  // namespace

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
      return from + (inBandMessage(result, "start") ? result.message.substr(5)
                                                    : " is free but in no region and cannot be "
                                                      "joined to one");
    case PlanStatus::kGoalNotCovered:
      return to + (inBandMessage(result, "goal") ? result.message.substr(4)
                                                 : " is free but in no region and cannot be "
                                                   "joined to one");
    default:
      return "";
  }
}

}  // namespace voxroad
