#include "plan/query_run.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <limits>
#include <utility>

namespace voxroad {
namespace {

/// Consecutive waypoints this close (metres) are one.
constexpr double kSameWaypointM = 1e-9;

/// The path without its empty segments. A transition point can coincide with the start, the
/// goal or the next one (a sequence through a corner): such a waypoint goes (the goal replaces
/// one on it), and the next segment's region holds the point (to the polytopes' tolerance,
/// checked by assemble). Unless that leaves no segment in a region: then the first empty
/// segment in a region is put back (an end on the point where the other end's joining segment
/// enters its region; corridors need that region).
void dropRepeatedWaypoints(std::vector<Vec3>& waypoints, std::vector<int>& regions) {
  const std::size_t n = waypoints.size();
  std::vector<Vec3> kept{waypoints.front()};
  std::vector<int> kept_regions;
  // The first dropped empty segment in a region: where it went, its end and its region.
  std::size_t dropped_at = 0;
  Vec3 dropped_point = Vec3::Zero();
  int dropped_region = -1;
  for (std::size_t k = 1; k < n; ++k) {
    if ((waypoints[k] - kept.back()).norm() <= kSameWaypointM && (k + 1 < n || kept.size() > 1)) {
      if (dropped_region < 0 && regions[k - 1] >= 0) {
        dropped_at = kept.size();
        dropped_point = waypoints[k];
        dropped_region = regions[k - 1];
      }
      if (k + 1 == n) kept.back() = waypoints[k];
      continue;
    }
    kept.push_back(waypoints[k]);
    kept_regions.push_back(regions[k - 1]);
  }
  if (dropped_region >= 0 &&
      std::none_of(kept_regions.begin(), kept_regions.end(), [](int r) { return r >= 0; })) {
    kept.insert(kept.begin() + static_cast<std::ptrdiff_t>(dropped_at), dropped_point);
    kept_regions.insert(kept_regions.begin() + static_cast<std::ptrdiff_t>(dropped_at - 1),
                        dropped_region);
  }
  waypoints = std::move(kept);
  regions = std::move(kept_regions);
}

/// A query end of a 2D roadmap inside the layer, at the layer's height. Other points stay as
/// they are (above or below the layer, they are outside the map), as do those of a 3D roadmap.
Vec3 onLayer(const Roadmap& roadmap, const Vec3& p) {
  const VoxelFrame& frame = roadmap.frame();
  if (!frame.isPlanar()) return p;
  const double z = frame.toVoxelUnits(p).z();
  return z >= 0.0 && z < 1.0 ? frame.pointOnPlane(p.x(), p.y()) : p;
}

}  // namespace

QueryRun::QueryRun(QueryEngine& engine, const Roadmap& roadmap, const SegmentChecker& checker,
                   const Vec3& start, const Vec3& goal, const PlannerOptions& options,
                   const std::function<bool()>& should_stop)
    : engine_(engine),
      roadmap_(roadmap),
      checker_(checker),
      start_(onLayer(roadmap, start)),
      goal_(onLayer(roadmap, goal)),
      options_(options),
      t0_(Clock::now()),
      tol_(std::min(options.locate_tolerance_m, 0.24 * roadmap.frame().resolutionM())),
      weight_(options.heuristic_weight) {
  stop_.deadline = t0_ + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(options.time_limit_s));
  stop_.should_stop = &should_stop;
}

PlanResult QueryRun::run() {
  const auto locateIn = [&](const Vec3& p) { return engine_.locate(p, tol_); };
  const std::array<double, 2>* band = engine_.height_band_m ? &*engine_.height_band_m : nullptr;
  if (band) {
    if (const std::optional<PlanResult> out = endOutsideBand()) return *out;
  }
  s_ = locateQueryEnd(roadmap_, checker_, locateIn, start_, true, band);
  if (s_.status == PlanStatus::kSolved)
    g_ = locateQueryEnd(roadmap_, checker_, locateIn, goal_, false, band);
  result_.locate_ms = msSince(t0_);
  if (s_.status != PlanStatus::kSolved) return fail(s_.status, toString(s_.status));
  if (g_.status != PlanStatus::kSolved) return fail(g_.status, toString(g_.status));
  if (engine_.height_band_m) {
    if (const std::optional<PlanResult> out = keepEndsInBand()) return *out;
  }
  if (!endsShareComponent(roadmap_, s_, g_)) {
    return fail(PlanStatus::kUnreachable,
                "no region containing the start shares a graph component with one containing "
                "the goal");
  }
  lease_.emplace(engine_);
  ws_ = &**lease_;
  prepareWorkspace();

  {
    const auto ts = Clock::now();
    Candidate straight;
    const bool walked = straightCandidate(straight);
    result_.search_ms += msSince(ts);
    if (walked) {
      result_.unrefined_length_m = totalLength(straight);
      const auto tv = Clock::now();
      const bool valid = assemble(straight);
      result_.validate_ms = msSince(tv);
      if (valid) return finish();
    }
    // A search floods the free space in front of obstacles near its target (there the
    // heuristic is low but the way round is long), so it runs from the end whose straight view
    // of the other end is blocked sooner: measured by the same walk from the goal.
    if (options_.choose_direction && !options_.exact_transition_search && !s_.joined &&
        !g_.joined) {
      const auto tw = Clock::now();
      std::vector<int> sequence;
      std::vector<Vec3> exits;
      first_backward_ = walkStraight(g_.regions, goal_, start_, sequence, exits) < forward_reach_;
      result_.search_ms += msSince(tw);
    }
  }

  Candidate first;
  if (!searchChosen(first)) {
    // Without a band the components prove that a path exists, so only the time can end the
    // search without one.
    if (engine_.height_band_m && !stop_()) {
      return fail(PlanStatus::kUnreachable,
                  "no way through the regions inside the height band " + bandText());
    }
    return fail(PlanStatus::kTimeout, "time limit before a path");
  }
  Candidate best = first;
  double best_length = totalLength(first);
  result_.unrefined_length_m = best_length;

  // Round 0 refines the first sequence; round 1 (region search) the search in the other
  // direction; later rounds re-search with every refined transition point so far as the edges'
  // costs.
  std::vector<std::vector<int>> tried;
  Candidate current = first;
  const bool short_search = !options_.exact_transition_search &&
                            options_.short_search_expansions > 0 &&
                            result_.search_expansions <= options_.short_search_expansions;
  const int alternatives = options_.alternatives > 0 ? options_.alternatives : short_search ? 1 : 0;
  for (int round = 0; round <= alternatives; ++round) {
    if (round > 0) {
      if (stop_()) break;
      const bool other_direction = round == 1 && !options_.exact_transition_search;
      if (!(other_direction ? searchRegions(current, !first_backward_) : searchChosen(current)))
        break;
      if (std::find(tried.begin(), tried.end(), current.sequence) != tried.end()) {
        if (other_direction) continue;
        break;
      }
    }
    tried.push_back(current.sequence);
    refineCandidate(current);
    const double length = totalLength(current);
    if (length < best_length) {
      best_length = length;
      best = current;
    }
    for (std::size_t k = 0; k < current.edges.size(); ++k) {
      if (current.edges[k] >= 0) overrideTransition(current.edges[k], current.points[k]);
    }
  }

  // Fall back on the first search's unrefined path.
  const auto tv = Clock::now();
  const bool ok = assemble(best) || assemble(first);
  result_.validate_ms = msSince(tv);
  if (!ok) {
    result_.waypoints.clear();
    result_.regions.clear();
    return fail(PlanStatus::kValidationFailed, "every candidate path failed the segment check");
  }
  return finish();
}

std::string QueryRun::bandText() const {
  const std::array<double, 2>& band = *engine_.height_band_m;
  char buf[96];
  std::snprintf(buf, sizeof buf, "z in [%g, %g] m", band[0], band[1]);
  return buf;
}

bool QueryRun::inBand(const Vec3& p) const {
  const std::array<double, 2>& band = *engine_.height_band_m;
  return p.z() >= band[0] - kGeometryTolerance && p.z() <= band[1] + kGeometryTolerance;
}

std::optional<PlanResult> QueryRun::endOutsideBand() {
  for (const bool start : {true, false}) {
    if (!inBand(start ? start_ : goal_)) {
      return fail(
          start ? PlanStatus::kStartNotCovered : PlanStatus::kGoalNotCovered,
          std::string(start ? "start" : "goal") + " is outside the height band " + bandText());
    }
  }
  return std::nullopt;
}

std::optional<PlanResult> QueryRun::keepEndsInBand() {
  // A joined end keeps the regions whose joining point is in the band: the joining segment
  // then lies in it too.
  for (QueryEnd* end : {&s_, &g_}) {
    const bool start = end == &s_;
    std::size_t kept = 0;
    for (std::size_t i = 0; i < end->regions.size(); ++i) {
      if (!inBand(end->points[i])) continue;
      end->regions[kept] = end->regions[i];
      end->points[kept] = end->points[i];
      ++kept;
    }
    end->regions.resize(kept);
    end->points.resize(kept);
    if (kept == 0) {
      return fail(start ? PlanStatus::kStartNotCovered : PlanStatus::kGoalNotCovered,
                  std::string(start ? "start" : "goal") +
                      " is joined to no region inside the height band " + bandText());
    }
  }
  return std::nullopt;
}

void QueryRun::prepareWorkspace() {
  // index_in_s[r] / index_in_g[r]: 1 + the index of region r in s_.regions / g_.regions, 0 for
  // other regions (cleared where the previous query of this workspace set them).
  std::vector<int>& index_in_s = ws_->index_in_s;
  std::vector<int>& index_in_g = ws_->index_in_g;
  index_in_s.resize(roadmap_.regions().size(), 0);
  index_in_g.resize(roadmap_.regions().size(), 0);
  for (const int r : ws_->end_regions) {
    index_in_s[static_cast<std::size_t>(r)] = 0;
    index_in_g[static_cast<std::size_t>(r)] = 0;
  }
  ws_->end_regions.assign(s_.regions.begin(), s_.regions.end());
  ws_->end_regions.insert(ws_->end_regions.end(), g_.regions.begin(), g_.regions.end());
  for (std::size_t i = 0; i < s_.regions.size(); ++i)
    index_in_s[static_cast<std::size_t>(s_.regions[i])] = static_cast<int>(i) + 1;
  for (std::size_t i = 0; i < g_.regions.size(); ++i)
    index_in_g[static_cast<std::size_t>(g_.regions[i])] = static_cast<int>(i) + 1;

  edge_count_ = engine_.witness.size();
  first_start_ = 2 * edge_count_;
  goal_state_ = first_start_ + s_.regions.size();

  // The region search's arrays, sized once per workspace; every search resets cost and closed
  // where the previous one set them, and writes the others before it reads them.
  region_count_ = roadmap_.regions().size();
  ws_->cost.resize(region_count_ + 1, std::numeric_limits<double>::infinity());
  ws_->parent.resize(region_count_ + 1);
  ws_->entry.resize(region_count_ + 1);
  ws_->point.resize(region_count_);
  ws_->closed.resize(region_count_ + 1, 0);
  ws_->lazy_begin.resize(region_count_);
  ws_->lazy_end.resize(region_count_);
}

void QueryRun::refineCandidate(Candidate& c) {
  const auto tr = Clock::now();
  result_.refine_sweeps += refine(engine_.packed, c.sequence, s_.points[c.start_index],
                                  g_.points[c.goal_index], c.points, options_, &stop_);
  for (int pass = 0; pass < 4 && !stop_() && shortcut(c); ++pass) {
    result_.refine_sweeps += refine(engine_.packed, c.sequence, s_.points[c.start_index],
                                    g_.points[c.goal_index], c.points, options_, &stop_);
  }
  result_.refine_ms += msSince(tr);
  ++result_.sequences_tried;
}

double QueryRun::totalLength(const Candidate& c) const {
  return startOffset(c.start_index) +
         pathLength(s_.points[c.start_index], c.points, g_.points[c.goal_index]) +
         goalOffset(c.goal_index);
}

PlanResult QueryRun::fail(PlanStatus status, const std::string& message) {
  result_.status = status;
  result_.message = message;
  result_.total_ms = msSince(t0_);
  return result_;
}

PlanResult QueryRun::finish() {
  const auto length = [this] {
    double sum = 0.0;
    for (std::size_t k = 0; k + 1 < result_.waypoints.size(); ++k)
      sum += (result_.waypoints[k + 1] - result_.waypoints[k]).norm();
    return sum;
  };
  result_.region_path_length_m = length();
  result_.region_path = result_.waypoints;
  result_.region_path_regions = result_.regions;
  if (options_.straighten) {
    const auto ts = Clock::now();
    straighten();
    result_.straighten_ms = msSince(ts);
  }
  result_.length_m = length();
  result_.status = PlanStatus::kSolved;
  result_.total_ms = msSince(t0_);
  return result_;
}

bool QueryRun::assemble(const Candidate& c) {
  result_.waypoints.clear();
  result_.regions.clear();
  if (s_.joined) {
    result_.waypoints.push_back(start_);
    result_.regions.push_back(-1);
  }
  result_.waypoints.push_back(s_.points[c.start_index]);
  for (std::size_t k = 0; k < c.points.size(); ++k) {
    result_.waypoints.push_back(c.points[k]);
    result_.regions.push_back(c.sequence[k]);
  }
  result_.waypoints.push_back(g_.points[c.goal_index]);
  result_.regions.push_back(c.sequence.back());
  if (g_.joined) {
    result_.waypoints.push_back(goal_);
    result_.regions.push_back(-1);
  }
  // The regions of a 2D roadmap are prisms over the layer: a point keeps its region at any
  // height of the layer.
  if (roadmap_.isPlanar()) {
    for (Vec3& p : result_.waypoints)
      p = roadmap_.frame().pointOnPlane(p.x(), p.y());
  }
  dropRepeatedWaypoints(result_.waypoints, result_.regions);
  for (std::size_t k = 0; k + 1 < result_.waypoints.size(); ++k) {
    const int r = result_.regions[k];
    if (r >= 0) {
      const RowSpan poly = engine_.packed.of(r);
      if (!poly.contains(result_.waypoints[k]) || !poly.contains(result_.waypoints[k + 1]))
        return false;
    }
    if (!checker_.segmentIsFree(result_.waypoints[k], result_.waypoints[k + 1])) return false;
  }
  return true;
}

}  // namespace voxroad
