#include "voxroad/plan/roadmap_query.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_map>
#include <utility>

#include "voxroad/error.hpp"

namespace voxroad {

namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Stop test shared by the search and the refinement: the deadline or the caller's request.
struct StopRule {
  Clock::time_point deadline;
  const std::function<bool()>* should_stop = nullptr;
  bool operator()() const {
    return Clock::now() >= deadline || (should_stop && *should_stop && (*should_stop)());
  }
};

double pathLength(const Vec3& start, const std::vector<Vec3>& inner, const Vec3& goal) {
  double length = 0.0;
  Vec3 prev = start;
  for (const Vec3& p : inner) {
    length += (p - prev).norm();
    prev = p;
  }
  return length + (goal - prev).norm();
}

/// Unit direction of x - p, or zero when x == p (a valid subgradient of |x - p| there).
Vec3 unitFrom(const Vec3& p, const Vec3& x) {
  const Vec3 d = x - p;
  const double n = d.norm();
  return n > 1e-15 ? Vec3(d / n) : Vec3::Zero();
}

bool inBoth(const HPolytope& p, const HPolytope& q, const Vec3& x) {
  return p.contains(x) && q.contains(x);
}

/// min |x - a| + |x - c| subject to x in P ∩ Q, from the feasible point x0.
///
/// Fast path: if the segment a -> c meets P ∩ Q, the optimum is |a - c| and the point of that
/// piece nearest to x0 is returned. Otherwise Kelley's cutting planes on the epigraph: the LP
/// min t s.t. x in P ∩ Q, t >= |a - c|, t >= f(y_j) + g_j . (x - y_j) (one cut per iterate)
/// gives a lower bound, the best iterate an upper bound; stop when the gap is <= gap_tol_m.
/// Never returns a point worse than x0. Solved in a frame centred on x0.
Vec3 solveWaypoint(const HPolytope& p, const HPolytope& q, const Vec3& a, const Vec3& c,
                   const Vec3& x0, double gap_tol_m, int max_iterations) {
  const auto f = [&](const Vec3& x) { return (x - a).norm() + (x - c).norm(); };
  // Fast path: clip the segment a + s (c - a), s in [0, 1], by every row.
  {
    const Vec3 d = c - a;
    double lo = 0.0;
    double hi = 1.0;
    const auto clip = [&](const HPolytope& poly) {
      for (int i = 0; i < poly.rows() && lo <= hi; ++i) {
        const Vec3 n = poly.A().row(i).transpose();
        const double nd = n.dot(d);
        const double slack = poly.b()[i] - n.dot(a);
        if (std::abs(nd) < 1e-15) {
          if (slack < 0.0) hi = -1.0;
        } else if (nd > 0.0) {
          hi = std::min(hi, slack / nd);
        } else {
          lo = std::max(lo, slack / nd);
        }
      }
    };
    clip(p);
    clip(q);
    if (lo <= hi) {
      const double dd = d.squaredNorm();
      const double s0 = dd > 0.0 ? d.dot(x0 - a) / dd : 0.0;
      const Vec3 x = a + std::clamp(s0, lo, hi) * d;
      if (inBoth(p, q, x) && f(x) <= f(x0)) return x;
    }
  }

  const int fixed_rows = p.rows() + q.rows() + 1;
  Eigen::MatrixXd lp_a(fixed_rows + max_iterations + 1, 4);
  Eigen::VectorXd lp_b(fixed_rows + max_iterations + 1);
  int m = 0;
  for (const HPolytope* poly : {&p, &q}) {
    for (int i = 0; i < poly->rows(); ++i, ++m) {
      const Vec3 n = poly->A().row(i).transpose();
      lp_a.row(m) << n.x(), n.y(), n.z(), 0.0;
      lp_b[m] = poly->b()[i] - n.dot(x0);
    }
  }
  lp_a.row(m) << 0.0, 0.0, 0.0, -1.0;
  lp_b[m] = -(a - c).norm();
  ++m;
  const Eigen::Vector4d objective(0.0, 0.0, 0.0, -1.0);
  Vec3 best = x0;
  double best_f = f(x0);
  const auto addCut = [&](const Vec3& x) {
    const Vec3 g = unitFrom(a, x) + unitFrom(c, x);
    const Vec3 y = x - x0;
    lp_a.row(m) << g.x(), g.y(), g.z(), -1.0;
    lp_b[m] = g.dot(y) - f(x);
    ++m;
  };
  addCut(x0);
  for (int it = 0; it < max_iterations; ++it) {
    const lp::Result r = lp::maximise(lp_a.topRows(m), lp_b.head(m), objective);
    if (r.status != lp::Status::kOptimal) break;
    const double lower = -r.value;
    const Vec3 x = x0 + r.x.head<3>();
    const double fx = f(x);
    if (fx < best_f && inBoth(p, q, x)) {
      best = x;
      best_f = fx;
    }
    if (best_f - lower <= gap_tol_m) break;
    addCut(x);
  }
  return best;
}

int refine(const Roadmap& roadmap, const std::vector<int>& sequence, const Vec3& start,
           const Vec3& goal, std::vector<Vec3>& waypoints, const PlannerOptions& options,
           const StopRule* stop) {
  VOXROAD_ASSERT(waypoints.size() + 1 == sequence.size(), "one waypoint per transition");
  const std::size_t n = waypoints.size();
  if (n == 0) return 0;
  const double gap_tol = 0.1 * options.refine_tolerance_m;
  double length = pathLength(start, waypoints, goal);
  int sweeps = 0;
  for (; sweeps < options.refine_max_sweeps; ++sweeps) {
    if (stop && (*stop)()) break;
    const bool forward = sweeps % 2 == 0;
    for (std::size_t step = 0; step < n; ++step) {
      const std::size_t k = forward ? step : n - 1 - step;
      const Vec3& a = k == 0 ? start : waypoints[k - 1];
      const Vec3& c = k + 1 == n ? goal : waypoints[k + 1];
      const HPolytope& p = roadmap.regions[static_cast<std::size_t>(sequence[k])].polytope;
      const HPolytope& q = roadmap.regions[static_cast<std::size_t>(sequence[k + 1])].polytope;
      waypoints[k] =
          solveWaypoint(p, q, a, c, waypoints[k], gap_tol, options.subproblem_max_iterations);
    }
    const double next = pathLength(start, waypoints, goal);
    const double gain = length - next;
    length = next;
    if (gain < options.refine_tolerance_m) {
      ++sweeps;
      break;
    }
  }
  return sweeps;
}

/// A located query end: the regions containing it (or the one it is joined to).
struct End {
  PlanStatus status = PlanStatus::kSolved;
  std::vector<int> regions;
  bool joined = false;        ///< joined to regions.front() by a free segment to its interior point
  Vec3 point = Vec3::Zero();  ///< where the search starts (the end, or the interior point)
};

}  // namespace

void PlannerOptions::validate() const {
  if (!(std::isfinite(time_limit_s) && time_limit_s > 0.0))
    throwInputError("planner option time_limit_s: expected a finite value > 0, got ", time_limit_s);
  if (alternatives < 0)
    throwInputError("planner option alternatives: expected >= 0, got ", alternatives);
  if (!(std::isfinite(refine_tolerance_m) && refine_tolerance_m > 0.0))
    throwInputError("planner option refine_tolerance_m: expected a finite value > 0, got ",
                    refine_tolerance_m);
  if (refine_max_sweeps < 1)
    throwInputError("planner option refine_max_sweeps: expected >= 1, got ", refine_max_sweeps);
  if (subproblem_max_iterations < 1)
    throwInputError("planner option subproblem_max_iterations: expected >= 1, got ",
                    subproblem_max_iterations);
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

struct RoadmapQuery::Impl {
  struct Arc {
    int to;
    int edge;
  };
  std::vector<std::vector<Arc>> adjacency;  ///< per region
  std::vector<Vec3> witness;                ///< per edge
  std::vector<std::pair<int, int>> ends;    ///< per edge (u, v)
};

RoadmapQuery::RoadmapQuery(const Roadmap& roadmap)
    : roadmap_(roadmap), checker_(roadmap), impl_(std::make_unique<Impl>()) {
  const std::size_t n = roadmap.regions.size();
  if (boost::num_vertices(roadmap.graph) != n || roadmap.components.component.size() != n ||
      roadmap.index.gridVoxels() != roadmap.map.voxelCount()) {
    throwInputError("roadmap query: the roadmap's index is not current (call rebuildIndex())");
  }
  impl_->adjacency.resize(n);
  for (auto [it, end] = boost::edges(roadmap.graph); it != end; ++it) {
    const int u = static_cast<int>(boost::source(*it, roadmap.graph));
    const int v = static_cast<int>(boost::target(*it, roadmap.graph));
    const int e = static_cast<int>(impl_->witness.size());
    impl_->witness.push_back(roadmap.graph[*it].witness_m);
    impl_->ends.emplace_back(u, v);
    impl_->adjacency[static_cast<std::size_t>(u)].push_back({v, e});
    impl_->adjacency[static_cast<std::size_t>(v)].push_back({u, e});
  }
}

RoadmapQuery::~RoadmapQuery() = default;

PlanResult RoadmapQuery::plan(const Vec3& start, const Vec3& goal, const PlannerOptions& options,
                              const std::function<bool()>& should_stop) const {
  options.validate();
  const auto t0 = Clock::now();
  StopRule stop;
  stop.deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options.time_limit_s));
  stop.should_stop = &should_stop;
  PlanResult result;
  const Roadmap& rm = roadmap_;
  const double tol = std::min(options.locate_tolerance_m, 0.24 * rm.map.resolution_m);

  const auto locateEnd = [&](const Vec3& p, bool is_start) {
    End end;
    end.point = p;
    const Vec3 q = (p - rm.map.corner_m) / rm.map.resolution_m;
    bool inside = q.allFinite();
    for (int axis = 0; axis < 3 && inside; ++axis)
      inside = q[axis] >= 0.0 && q[axis] < rm.map.dims[axis];
    if (!inside) {
      end.status = is_start ? PlanStatus::kStartOutside : PlanStatus::kGoalOutside;
      return end;
    }
    if (!checker_.pointIsFree(p)) {
      end.status = is_start ? PlanStatus::kStartOccupied : PlanStatus::kGoalOccupied;
      return end;
    }
    end.regions = rm.locate(p, tol);
    if (!end.regions.empty()) return end;
    // Free but in no polytope: join it to a region of its voxel's convex grids by a free
    // straight segment to that region's interior point (nearest first).
    const auto nx = static_cast<std::size_t>(rm.map.dims.x());
    const auto ny = static_cast<std::size_t>(rm.map.dims.y());
    const std::size_t linear =
        static_cast<std::size_t>(q.x()) +
        nx * (static_cast<std::size_t>(q.y()) + ny * static_cast<std::size_t>(q.z()));
    std::vector<std::pair<double, int>> candidates;
    for (const std::uint32_t r : rm.index.regionsAt(linear)) {
      candidates.emplace_back((rm.regions[r].interior_point_m - p).norm(), static_cast<int>(r));
    }
    std::sort(candidates.begin(), candidates.end());
    for (const auto& [distance, r] : candidates) {
      const Vec3& c = rm.regions[static_cast<std::size_t>(r)].interior_point_m;
      if (checker_.segmentIsFree(p, c)) {
        end.regions = {r};
        end.joined = true;
        end.point = c;
        return end;
      }
    }
    end.status = is_start ? PlanStatus::kStartNotCovered : PlanStatus::kGoalNotCovered;
    return end;
  };

  const End s = locateEnd(start, true);
  const End g = s.status == PlanStatus::kSolved ? locateEnd(goal, false) : End{};
  result.locate_ms = msSince(t0);
  const auto fail = [&](PlanStatus status, const std::string& message) {
    result.status = status;
    result.message = message;
    result.total_ms = msSince(t0);
    return result;
  };
  if (s.status != PlanStatus::kSolved) return fail(s.status, toString(s.status));
  if (g.status != PlanStatus::kSolved) return fail(g.status, toString(g.status));

  // Reachability is decided by the components (exact: the graph is connected exactly where
  // the covered free space is).
  std::vector<char> goal_component(static_cast<std::size_t>(rm.componentCount()), 0);
  for (const int r : g.regions)
    goal_component[static_cast<std::size_t>(rm.componentOf(r))] = 1;
  bool reachable = false;
  for (const int r : s.regions)
    reachable |= goal_component[static_cast<std::size_t>(rm.componentOf(r))] != 0;
  if (!reachable) {
    return fail(PlanStatus::kUnreachable,
                "no region containing the start shares a graph component with one containing "
                "the goal");
  }
  std::vector<char> is_goal_region(rm.regions.size(), 0);
  for (const int r : g.regions)
    is_goal_region[static_cast<std::size_t>(r)] = 1;

  // ---- A* over transition states -------------------------------------------------------------
  // State 2e + 0 enters ends[e].second through edge e, 2e + 1 enters ends[e].first; state
  // 2E + i is start region i; state 2E + S is the goal. Point of an edge state: transitionOf(e).
  const std::size_t edge_count = impl_->witness.size();
  const std::size_t first_start = 2 * edge_count;
  const std::size_t goal_state = first_start + s.regions.size();
  // Transition point of each edge: its witness, or the refined waypoint of an earlier sequence
  // (alternatives); only the overridden edges are stored.
  std::unordered_map<int, Vec3> refined;
  const auto transitionOf = [&](int e) -> const Vec3& {
    if (!refined.empty()) {
      const auto it = refined.find(e);
      if (it != refined.end()) return it->second;
    }
    return impl_->witness[static_cast<std::size_t>(e)];
  };
  const auto regionOf = [&](std::size_t state) {
    if (state >= first_start) return s.regions[state - first_start];
    const auto& e = impl_->ends[state / 2];
    return state % 2 == 0 ? e.second : e.first;
  };
  const auto pointOf = [&](std::size_t state) -> const Vec3& {
    return state >= first_start ? s.point : transitionOf(static_cast<int>(state / 2));
  };
  std::vector<double> cost;
  std::vector<std::size_t> parent;
  std::vector<char> closed;

  // Returns the region sequence and the transition edges of the best path, or empty on stop.
  const auto search = [&](std::vector<int>& sequence, std::vector<int>& edges) {
    const auto ts = Clock::now();
    cost.assign(goal_state + 1, std::numeric_limits<double>::infinity());
    parent.resize(goal_state + 1);
    closed.assign(goal_state + 1, 0);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    const auto h = [&](const Vec3& p) { return (p - g.point).norm(); };
    for (std::size_t i = 0; i < s.regions.size(); ++i) {
      cost[first_start + i] = 0.0;
      parent[first_start + i] = first_start + i;
      open.emplace(h(s.point), first_start + i);
    }
    bool found = false;
    std::size_t pops = 0;
    while (!open.empty()) {
      const auto [f, state] = open.top();
      open.pop();
      if (closed[state]) continue;
      closed[state] = 1;
      if (state == goal_state) {
        found = true;
        break;
      }
      if (++pops % 256 == 0 && stop()) break;
      const int region = regionOf(state);
      const Vec3& here = pointOf(state);
      const double base = cost[state];
      const auto relax = [&](std::size_t next, const Vec3& there) {
        const double c = base + (there - here).norm();
        if (c < cost[next]) {
          cost[next] = c;
          parent[next] = state;
          open.emplace(c + h(there), next);
        }
      };
      if (is_goal_region[static_cast<std::size_t>(region)]) relax(goal_state, g.point);
      const int via = state >= first_start ? -1 : static_cast<int>(state / 2);
      for (const Impl::Arc& arc : impl_->adjacency[static_cast<std::size_t>(region)]) {
        if (arc.edge == via) continue;
        const auto& e = impl_->ends[static_cast<std::size_t>(arc.edge)];
        const std::size_t next =
            2 * static_cast<std::size_t>(arc.edge) + (arc.to == e.second ? 0 : 1);
        if (!closed[next]) relax(next, transitionOf(arc.edge));
      }
    }
    result.search_ms += msSince(ts);
    sequence.clear();
    edges.clear();
    if (!found) return false;
    std::size_t state = parent[goal_state];
    std::vector<std::size_t> chain;
    for (;;) {
      chain.push_back(state);
      if (parent[state] == state) break;
      state = parent[state];
    }
    std::reverse(chain.begin(), chain.end());
    for (const std::size_t st : chain) {
      sequence.push_back(regionOf(st));
      if (st < first_start) edges.push_back(static_cast<int>(st / 2));
    }
    return true;
  };

  // Region-level A* (the default): one state per region, entered at the transition point of
  // the edge it was first reached through (the cheaper search of docs/planning.md).
  const std::size_t region_count = rm.regions.size();
  std::vector<double> rcost(region_count + 1);
  std::vector<int> rparent(region_count + 1);
  std::vector<int> rentry(region_count + 1);  // entry edge, -1 for a start region
  std::vector<char> rclosed(region_count + 1);
  const auto searchRegions = [&](std::vector<int>& sequence, std::vector<int>& edges) {
    const auto ts = Clock::now();
    std::fill(rcost.begin(), rcost.end(), std::numeric_limits<double>::infinity());
    std::fill(rclosed.begin(), rclosed.end(), 0);
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    const int goal_node = static_cast<int>(region_count);
    const auto h = [&](const Vec3& p) { return (p - g.point).norm(); };
    const auto entryPoint = [&](int r) -> const Vec3& {
      const int e = rentry[static_cast<std::size_t>(r)];
      return e < 0 ? s.point : transitionOf(e);
    };
    for (const int r : s.regions) {
      rcost[static_cast<std::size_t>(r)] = 0.0;
      rparent[static_cast<std::size_t>(r)] = -1;
      rentry[static_cast<std::size_t>(r)] = -1;
      open.emplace(h(s.point), r);
    }
    bool found = false;
    std::size_t pops = 0;
    while (!open.empty()) {
      const int r = open.top().second;
      open.pop();
      if (rclosed[static_cast<std::size_t>(r)]) continue;
      rclosed[static_cast<std::size_t>(r)] = 1;
      if (r == goal_node) {
        found = true;
        break;
      }
      if (++pops % 256 == 0 && stop()) break;
      const Vec3& here = entryPoint(r);
      const double base = rcost[static_cast<std::size_t>(r)];
      if (is_goal_region[static_cast<std::size_t>(r)]) {
        const double c = base + (g.point - here).norm();
        if (c < rcost[region_count]) {
          rcost[region_count] = c;
          rparent[region_count] = r;
          open.emplace(c, goal_node);
        }
      }
      for (const Impl::Arc& arc : impl_->adjacency[static_cast<std::size_t>(r)]) {
        const auto next = static_cast<std::size_t>(arc.to);
        if (rclosed[next]) continue;
        const Vec3& there = transitionOf(arc.edge);
        const double c = base + (there - here).norm();
        if (c < rcost[next]) {
          rcost[next] = c;
          rparent[next] = r;
          rentry[next] = arc.edge;
          open.emplace(c + h(there), arc.to);
        }
      }
    }
    result.search_ms += msSince(ts);
    sequence.clear();
    edges.clear();
    if (!found) return false;
    for (int r = rparent[region_count]; r >= 0; r = rparent[static_cast<std::size_t>(r)]) {
      sequence.push_back(r);
      if (rentry[static_cast<std::size_t>(r)] >= 0)
        edges.push_back(rentry[static_cast<std::size_t>(r)]);
    }
    std::reverse(sequence.begin(), sequence.end());
    std::reverse(edges.begin(), edges.end());
    return true;
  };
  const auto searchChosen = [&](std::vector<int>& sequence, std::vector<int>& edges) {
    return options.exact_transition_search ? search(sequence, edges)
                                           : searchRegions(sequence, edges);
  };

  std::vector<int> sequence;
  std::vector<int> edges;
  if (!searchChosen(sequence, edges)) return fail(PlanStatus::kTimeout, "time limit before a path");

  const auto collect = [&](const std::vector<int>& es) {
    std::vector<Vec3> pts;
    for (const int e : es)
      pts.push_back(transitionOf(e));
    return pts;
  };
  std::vector<Vec3> best_points = collect(edges);
  std::vector<int> best_sequence = sequence;
  double best_length = pathLength(s.point, best_points, g.point);
  result.unrefined_length_m = best_length + (start - s.point).norm() + (goal - g.point).norm();
  std::vector<std::vector<int>> tried;
  for (int round = 0; round <= options.alternatives; ++round) {
    tried.push_back(sequence);
    std::vector<Vec3> points = collect(edges);
    const auto tr = Clock::now();
    result.refine_sweeps += refine(rm, sequence, s.point, g.point, points, options, &stop);
    result.refine_ms += msSince(tr);
    ++result.sequences_tried;
    const double length = pathLength(s.point, points, g.point);
    if (length < best_length) {
      best_length = length;
      best_points = points;
      best_sequence = sequence;
    }
    if (round == options.alternatives || stop()) break;
    // Re-search with the refined transition points as the edges' costs.
    for (std::size_t k = 0; k < edges.size(); ++k)
      refined[edges[k]] = points[k];
    if (!searchChosen(sequence, edges)) break;
    if (std::find(tried.begin(), tried.end(), sequence) != tried.end()) break;
  }

  // ---- assemble and validate -------------------------------------------------------------------
  const auto tv = Clock::now();
  const auto assemble = [&](const std::vector<Vec3>& inner, const std::vector<int>& seq) {
    result.waypoints.clear();
    result.regions.clear();
    if (s.joined) {
      result.waypoints.push_back(start);
      result.regions.push_back(-1);
    }
    result.waypoints.push_back(s.point);
    for (std::size_t k = 0; k < inner.size(); ++k) {
      result.waypoints.push_back(inner[k]);
      result.regions.push_back(seq[k]);
    }
    result.waypoints.push_back(g.point);
    result.regions.push_back(seq.back());
    if (g.joined) {
      result.waypoints.push_back(goal);
      result.regions.push_back(-1);
    }
    for (std::size_t k = 0; k + 1 < result.waypoints.size(); ++k) {
      const int r = result.regions[k];
      if (r >= 0) {
        const HPolytope& poly = rm.regions[static_cast<std::size_t>(r)].polytope;
        if (!poly.contains(result.waypoints[k]) || !poly.contains(result.waypoints[k + 1]))
          return false;
      }
      if (!checker_.segmentIsFree(result.waypoints[k], result.waypoints[k + 1])) return false;
    }
    return true;
  };
  bool ok = assemble(best_points, best_sequence);
  if (!ok) {
    // Fall back on the first search's path through the witnesses.
    std::vector<int> seq;
    std::vector<int> es;
    refined.clear();
    if (searchChosen(seq, es)) ok = assemble(collect(es), seq);
  }
  result.validate_ms = msSince(tv);
  if (!ok) {
    result.waypoints.clear();
    result.regions.clear();
    return fail(PlanStatus::kValidationFailed, "every candidate path failed the segment check");
  }
  result.length_m = 0.0;
  for (std::size_t k = 0; k + 1 < result.waypoints.size(); ++k)
    result.length_m += (result.waypoints[k + 1] - result.waypoints[k]).norm();
  result.status = PlanStatus::kSolved;
  result.total_ms = msSince(t0);
  return result;
}

PlanResult planPath(const Roadmap& roadmap, const Vec3& start, const Vec3& goal,
                    const PlannerOptions& options) {
  options.validate();
  return RoadmapQuery(roadmap).plan(start, goal, options);
}

int refineWaypoints(const Roadmap& roadmap, const std::vector<int>& sequence, const Vec3& start,
                    const Vec3& goal, std::vector<Vec3>& waypoints, const PlannerOptions& options) {
  options.validate();
  return refine(roadmap, sequence, start, goal, waypoints, options, nullptr);
}

}  // namespace voxroad
