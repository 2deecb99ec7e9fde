#include "plan/query_run.hpp"

#include <limits>
#include <utility>

namespace voxroad {
namespace {

/// Upper bound on the straightening's greedy passes.
constexpr int kStraightenPasses = 4;

}  // namespace

// Walks the segment a -> b through the regions, from `first` (the regions holding a), each time
// taking the region at the current point that contains the longest further piece of it.
// Returns the parameter in [0, 1] where it stopped; 1: the segment lies in the regions of
// `sequence` (exit points in `exits`). From the start to the goal, that straight segment (the
// shortest possible path) needs no search.
double QueryRun::walkStraight(const std::vector<int>& first, const Vec3& a, const Vec3& b,
                              std::vector<int>& sequence, std::vector<Vec3>& exits) const {
  const Vec3 d = b - a;
  sequence.clear();
  exits.clear();
  double t = 0.0;
  for (int step = 0; step < 256; ++step) {
    const Vec3 here = a + t * d;
    const std::vector<int> candidates = step == 0 ? first : engine_.locate(here, tol_);
    double best_t = t;
    int best_r = -1;
    for (const int r : candidates) {
      double entry_t = -std::numeric_limits<double>::infinity();
      double exit_t = 1.0;
      clipToPolytope(engine_.packed.of(r), a, d, entry_t, exit_t);
      if (exit_t > best_t) {
        best_t = exit_t;
        best_r = r;
      }
    }
    if (best_r < 0 || best_t <= t + 1e-12) return t;
    sequence.push_back(best_r);
    t = best_t;
    if (t >= 1.0) return 1.0;
    exits.push_back(a + t * d);
  }
  return t;
}

// The straight segment start -> goal as a candidate, when the walk covers it.
bool QueryRun::straightCandidate(Candidate& out) {
  if (s_.joined || g_.joined) return false;
  out = Candidate{};
  forward_reach_ = walkStraight(s_.regions, start_, goal_, out.sequence, out.points);
  if (forward_reach_ < 1.0) return false;
  const int gi = ws_->index_in_g[static_cast<std::size_t>(out.sequence.back())];
  if (gi == 0) return false;
  out.edges.assign(out.points.size(), -1);
  out.start_index =
      static_cast<std::size_t>(ws_->index_in_s[static_cast<std::size_t>(out.sequence[0])] - 1);
  out.goal_index = static_cast<std::size_t>(gi - 1);
  return true;
}

// Shortcut through one region: when a region contains two path points P_i and P_j (j > i + 1;
// P_0 the start point, then the transitions, then the goal point), the regions between them are
// replaced by it: the segment P_i -> P_j lies in it, so the path only gets shorter. Greedy: the
// farthest P_j for each i, in one pass; returns whether anything changed.
bool QueryRun::shortcut(Candidate& c) const {
  std::vector<Vec3> pts;
  pts.push_back(s_.points[c.start_index]);
  pts.insert(pts.end(), c.points.begin(), c.points.end());
  pts.push_back(g_.points[c.goal_index]);
  const std::size_t m = c.sequence.size();  // segments; pts has m + 1 points
  Candidate out;
  out.start_index = c.start_index;
  out.goal_index = c.goal_index;
  bool changed = false;
  std::size_t i = 0;
  while (i < m) {
    int region = c.sequence[i];
    std::size_t j = i + 1;
    for (const int r : engine_.locate(pts[i], tol_)) {
      if (i == 0 && (s_.joined || ws_->index_in_s[static_cast<std::size_t>(r)] == 0)) continue;
      for (std::size_t k = m; k > j; --k) {
        if (k == m && (g_.joined || ws_->index_in_g[static_cast<std::size_t>(r)] == 0)) continue;
        if (engine_.contains(r, pts[k])) {
          region = r;
          j = k;
          break;
        }
      }
    }
    if (j > i + 1) {
      changed = true;
      if (i == 0)
        out.start_index =
            static_cast<std::size_t>(ws_->index_in_s[static_cast<std::size_t>(region)] - 1);
      if (j == m)
        out.goal_index =
            static_cast<std::size_t>(ws_->index_in_g[static_cast<std::size_t>(region)] - 1);
    }
    out.sequence.push_back(region);
    if (j < m) {
      out.points.push_back(pts[j]);
      int edge = -1;
      for (const QueryEngine::Arc& arc : engine_.arcsOf(region)) {
        if (arc.to == c.sequence[j]) edge = arc.edge;
      }
      out.edges.push_back(edge);
    }
    i = j;
  }
  if (changed) c = std::move(out);
  return changed;
}

// The straightening of a checked path (PlannerOptions::straighten): the start -> goal segment
// when it is free, otherwise a greedy pass, each kept waypoint skipping the following ones as
// long as the exact check finds the segment to the next one free. Every segment kept or made is
// free by SegmentChecker, so the path stays valid; it only gets shorter (triangle inequality).
void QueryRun::straighten() {
  std::vector<Vec3>& w = result_.waypoints;
  std::vector<int>& regions = result_.regions;
  const std::size_t n = w.size();
  if (n <= 2) return;
  std::vector<Vec3> out{w.front()};
  std::vector<int> out_regions;
  if (checker_.segmentIsFree(w.front(), w.back())) {
    out_regions.push_back(regionHolding(0, n - 1));
    out.push_back(w.back());
    w = std::move(out);
    regions = std::move(out_regions);
    return;
  }
  // A pass can make a waypoint see past the next kept one, so passes repeat while they drop
  // waypoints (a few: each removes most of the remaining ones).
  for (int pass = 0; pass < kStraightenPasses && w.size() > 2 && !stop_(); ++pass) {
    out.assign(1, w.front());
    out_regions.clear();
    std::size_t i = 0;
    while (i + 1 < w.size()) {
      std::size_t j = i + 1;
      while (j + 1 < w.size() && !stop_() && checker_.segmentIsFree(w[i], w[j + 1]))
        ++j;
      out_regions.push_back(j == i + 1 ? regions[i] : regionHolding(i, j));
      out.push_back(w[j]);
      i = j;
    }
    const bool dropped = out.size() < w.size();
    w.swap(out);
    regions.swap(out_regions);
    if (!dropped) break;
  }
}

int QueryRun::regionHolding(std::size_t i, std::size_t j) const {
  const std::vector<Vec3>& w = result_.waypoints;
  for (std::size_t k = i; k < j; ++k) {
    const int r = result_.regions[k];
    if (r >= 0 && engine_.contains(r, w[i]) && engine_.contains(r, w[j])) return r;
  }
  return -1;
}

}  // namespace voxroad
