#include "plan/query_run.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace voxroad {

const Vec3& QueryRun::transitionOf(int e) const {
  if (!overrides_.empty()) {
    const auto it = overrides_.find(e);
    if (it != overrides_.end()) return it->second;
  }
  return engine_.witness[static_cast<std::size_t>(e)];
}

// The edge's transition point moved towards the point of the segment here -> target nearest to
// it, as far as the intersection of the edge's two polytopes allows (row clipping), then slid
// along the face(s) that stopped it: at most three moves.
Vec3 QueryRun::pulledTransition(const QueryEngine::Arc& arc, int from, const Vec3& here,
                                const Vec3& target) const {
  Vec3 x = transitionOf(arc.edge);
  const Vec3 d = target - here;
  const double dd = d.squaredNorm();
  Vec3 blocked[2];
  int blocked_count = 0;
  for (int move = 0; move < 3; ++move) {
    const double t = dd > 0.0 ? std::clamp((x - here).dot(d) / dd, 0.0, 1.0) : 0.0;
    Vec3 dir = here + t * d - x;
    if (blocked_count == 1) {
      dir -= dir.dot(blocked[0]) * blocked[0];
    } else if (blocked_count == 2) {
      const Vec3 line = blocked[0].cross(blocked[1]);
      const double ll = line.squaredNorm();
      if (ll < 1e-12) break;
      dir = (dir.dot(line) / ll) * line;
    }
    if (dir.squaredNorm() < 1e-24) break;
    double step = 1.0;
    const Eigen::Vector4d* stop_row = nullptr;
    for (const int reg : {from, arc.to}) {
      for (const Eigen::Vector4d& row : engine_.packed.of(reg)) {
        const double nd = row.x() * dir.x() + row.y() * dir.y() + row.z() * dir.z();
        if (nd <= 1e-12) continue;  // the move does not approach this row's plane
        const double slack =
            std::max(0.0, row.w() - (row.x() * x.x() + row.y() * x.y() + row.z() * x.z()));
        // slack / nd < step without a division for the rows that do not stop the move.
        if (slack < step * nd) {
          step = slack / nd;
          stop_row = &row;
        }
      }
    }
    x += step * dir;
    if (stop_row == nullptr || blocked_count == 2) break;
    blocked[blocked_count++] = stop_row->head<3>();
  }
  return x;
}

int QueryRun::regionOf(std::size_t state) const {
  if (state >= first_start_) return s_.regions[state - first_start_];
  const auto& e = engine_.ends[state / 2];
  return state % 2 == 0 ? e.second : e.first;
}

const Vec3& QueryRun::pointOf(std::size_t state) const {
  return state >= first_start_ ? s_.points[state - first_start_]
                               : transitionOf(static_cast<int>(state / 2));
}

bool QueryRun::searchEdges(Candidate& out) {
  const auto ts = Clock::now();
  edge_cost_.assign(goal_state_ + 1, std::numeric_limits<double>::infinity());
  edge_parent_.resize(goal_state_ + 1);
  edge_closed_.assign(goal_state_ + 1, 0);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  for (std::size_t i = 0; i < s_.regions.size(); ++i) {
    edge_cost_[first_start_ + i] = startOffset(i);
    edge_parent_[first_start_ + i] = first_start_ + i;
    open.emplace(edge_cost_[first_start_ + i] + heuristic(s_.points[i]), first_start_ + i);
  }
  std::size_t goal_choice = 0;
  bool found = false;
  std::size_t pops = 0;
  while (!open.empty()) {
    const std::size_t state = open.top().second;
    open.pop();
    if (edge_closed_[state]) continue;
    edge_closed_[state] = 1;
    if (state == goal_state_) {
      found = true;
      break;
    }
    if (++pops % 256 == 0 && stop_()) break;
    const int region = regionOf(state);
    const Vec3& here = pointOf(state);
    const double base = edge_cost_[state];
    const int gi = ws_->index_in_g[static_cast<std::size_t>(region)];
    if (gi > 0) {
      const auto i = static_cast<std::size_t>(gi - 1);
      const double c = base + (g_.points[i] - here).norm() + goalOffset(i);
      if (c < edge_cost_[goal_state_]) {
        edge_cost_[goal_state_] = c;
        edge_parent_[goal_state_] = state;
        goal_choice = i;
        open.emplace(c, goal_state_);
      }
    }
    const int via = state >= first_start_ ? -1 : static_cast<int>(state / 2);
    for (const QueryEngine::Arc& arc : engine_.arcsOf(region)) {
      if (arc.edge == via) continue;
      const auto& e = engine_.ends[static_cast<std::size_t>(arc.edge)];
      const std::size_t next =
          2 * static_cast<std::size_t>(arc.edge) + (arc.to == e.second ? 0 : 1);
      if (edge_closed_[next]) continue;
      const Vec3& there = transitionOf(arc.edge);
      const double c = base + (there - here).norm();
      if (c < edge_cost_[next]) {
        edge_cost_[next] = c;
        edge_parent_[next] = state;
        open.emplace(c + heuristic(there), next);
      }
    }
  }
  result_.search_ms += msSince(ts);
  result_.search_expansions += static_cast<long long>(pops);
  if (!found) return false;
  std::vector<std::size_t> chain;
  for (std::size_t state = edge_parent_[goal_state_];; state = edge_parent_[state]) {
    chain.push_back(state);
    if (edge_parent_[state] == state) break;
  }
  std::reverse(chain.begin(), chain.end());
  out = Candidate{};
  for (const std::size_t st : chain) {
    out.sequence.push_back(regionOf(st));
    if (st < first_start_) {
      out.edges.push_back(static_cast<int>(st / 2));
      out.points.push_back(pointOf(st));
    }
  }
  out.start_index = chain.front() - first_start_;
  out.goal_index = goal_choice;
  return true;
}

// One state per region, entered at the transition point of the edge it was first reached
// through; with pull_transitions that point is moved towards the straight line to the target.
// backward: from the goal's regions to the start's (a different sequence is often found, since
// entry points depend on the direction); the candidate is returned start to goal.
bool QueryRun::searchRegions(Candidate& out, bool backward) {
  std::vector<double>& rcost = ws_->cost;
  std::vector<int>& rparent = ws_->parent;
  std::vector<int>& rentry = ws_->entry;
  std::vector<Vec3>& rpoint = ws_->point;
  std::vector<char>& rclosed = ws_->closed;
  std::vector<int>& touched = ws_->touched;
  using LazyArc = QueryEngine::LazyArc;
  using Item = QueryEngine::Item;
  std::vector<LazyArc>& lazy_pool = ws_->lazy_pool;
  std::vector<std::size_t>& lazy_begin = ws_->lazy_begin;
  std::vector<std::size_t>& lazy_end = ws_->lazy_end;
  const auto ts = Clock::now();
  const QueryEnd& from = backward ? g_ : s_;
  const Vec3& from_point = backward ? goal_ : start_;
  const std::vector<int>& target_index = backward ? ws_->index_in_s : ws_->index_in_g;
  const QueryEnd& to = backward ? s_ : g_;
  const Vec3& target = backward ? start_ : goal_;
  // Only the regions an earlier search reached have a cost or a closed flag to clear.
  for (const int r : touched) {
    rcost[static_cast<std::size_t>(r)] = std::numeric_limits<double>::infinity();
    rclosed[static_cast<std::size_t>(r)] = 0;
  }
  touched.clear();
  const auto setCost = [&](std::size_t r, double c) {
    if (rcost[r] == std::numeric_limits<double>::infinity()) touched.push_back(static_cast<int>(r));
    rcost[r] = c;
  };
  lazy_pool.clear();
  // Lazy evaluation: an expanded region's arcs get an estimate of their f (a lower bound of
  // the cost, the distance to the intersection of the two regions' boxes, plus the heuristic
  // at that nearest box point) and are kept in a heap by it; only the cheapest unevaluated arc
  // of each region is queued. When it reaches the top of the queue its transition point is
  // computed, it is queued again with its true cost, and the region's next arc is queued. The
  // heuristic part is not a bound (another point of the box may be nearer the target), so
  // this is not an exact A* over the search's own costs; the admissible estimate was measured
  // and gave longer paths after refinement (docs/planning.md).
  // A binary min-heap of its own: a popped arc is usually followed by its region's next arc,
  // which replaces the top in one sift instead of a pop and a push.
  std::vector<Item>& open = ws_->open;
  open.clear();
  const auto push = [&](const Item& x) {
    open.push_back(x);
    std::push_heap(open.begin(), open.end(), std::greater<>());
  };
  const auto replaceTop = [&](const Item& x) {
    const std::size_t n = open.size();
    std::size_t i = 0;
    for (std::size_t c = 1; c < n; c = 2 * i + 1) {
      if (c + 1 < n && open[c] > open[c + 1]) ++c;
      if (!(x > open[c])) break;
      open[i] = open[c];
      i = c;
    }
    open[i] = x;
  };
  const int goal_node = static_cast<int>(region_count_);
  const auto hTo = [&](const Vec3& x) { return weight_ * (x - target).norm(); };
  for (std::size_t i = 0; i < from.regions.size(); ++i) {
    const auto r = static_cast<std::size_t>(from.regions[i]);
    setCost(r, (from_point - from.points[i]).norm());
    rparent[r] = -1;
    rentry[r] = -1;
    rpoint[r] = from.points[i];
    push({rcost[r] + hTo(from.points[i]), from.regions[i], -1, -1});
  }
  std::size_t target_choice = 0;
  bool found = false;
  std::size_t pops = 0;
  while (!open.empty()) {
    const Item item = open.front();
    bool replaced = false;
    if (item.from >= 0) {
      // The item is the top of its region's heap: remove it and queue the next one.
      const auto p = static_cast<std::size_t>(item.from);
      const auto first = lazy_pool.begin() + static_cast<std::ptrdiff_t>(lazy_begin[p]);
      std::pop_heap(first, lazy_pool.begin() + static_cast<std::ptrdiff_t>(lazy_end[p]),
                    std::greater<>());
      if (--lazy_end[p] > lazy_begin[p]) {
        replaceTop({first->f, first->to, item.from, first->arc});
        replaced = true;
      }
    }
    if (!replaced) {
      std::pop_heap(open.begin(), open.end(), std::greater<>());
      open.pop_back();
    }
    const int r = item.node;
    if (rclosed[static_cast<std::size_t>(r)]) continue;
    if (item.from >= 0) {
      // Evaluate the arc item.from -> r.
      const auto p = static_cast<std::size_t>(item.from);
      const QueryEngine::Arc& arc = engine_.arcsOf(item.from)[static_cast<std::size_t>(item.arc)];
      const Vec3& here = rpoint[p];
      const Vec3 there = options_.pull_transitions ? pulledTransition(arc, item.from, here, target)
                                                   : transitionOf(arc.edge);
      const double c = rcost[p] + (there - here).norm();
      const auto next = static_cast<std::size_t>(r);
      if (c < rcost[next]) {
        setCost(next, c);
        rparent[next] = item.from;
        rentry[next] = arc.edge;
        rpoint[next] = there;
        push({c + hTo(there), r, -1, -1});
      }
      continue;
    }
    if (r != goal_node && item.f > rcost[static_cast<std::size_t>(r)] +
                                       hTo(rpoint[static_cast<std::size_t>(r)]) + 1e-12) {
      continue;  // a stale entry of an improved region
    }
    rclosed[static_cast<std::size_t>(r)] = 1;
    if (r == goal_node) {
      found = true;
      break;
    }
    if (++pops % 256 == 0 && stop_()) break;
    const Vec3 here = rpoint[static_cast<std::size_t>(r)];
    const double base = rcost[static_cast<std::size_t>(r)];
    const int ti = target_index[static_cast<std::size_t>(r)];
    if (ti > 0) {
      const auto i = static_cast<std::size_t>(ti - 1);
      const double c = base + (to.points[i] - here).norm() + (target - to.points[i]).norm();
      if (c < rcost[region_count_]) {
        setCost(region_count_, c);
        rparent[region_count_] = r;
        target_choice = i;
        push({c, goal_node, -1, -1});
      }
    }
    const QueryEngine::ArcRange arcs = engine_.arcsOf(r);
    lazy_begin[static_cast<std::size_t>(r)] = lazy_pool.size();
    for (std::size_t k = 0; k < arcs.size(); ++k) {
      const auto next = static_cast<std::size_t>(arcs[k].to);
      // Reached already at no more than this region's cost: no transition point can improve.
      if (rclosed[next] || rcost[next] <= base) continue;
      const Vec3 nearest =
          here.cwiseMax(arcs[k].lo.cast<double>()).cwiseMin(arcs[k].hi.cast<double>());
      const double bound = base + (nearest - here).norm();
      if (bound >= rcost[next]) continue;
      const double f = bound + hTo(nearest);
      if (f >= rcost[region_count_]) continue;
      lazy_pool.push_back({f, static_cast<int>(k), arcs[k].to});
    }
    const std::size_t first_arc = lazy_begin[static_cast<std::size_t>(r)];
    lazy_end[static_cast<std::size_t>(r)] = lazy_pool.size();
    if (first_arc < lazy_pool.size()) {
      std::make_heap(lazy_pool.begin() + static_cast<std::ptrdiff_t>(first_arc), lazy_pool.end(),
                     std::greater<>());
      const LazyArc& top = lazy_pool[first_arc];
      push({top.f, top.to, r, top.arc});
    }
  }
  result_.search_ms += msSince(ts);
  result_.search_expansions += static_cast<long long>(pops);
  if (!found) return false;
  // Collected from the target back to the origin, i.e. start to goal when backward.
  out = Candidate{};
  for (int r = rparent[region_count_]; r >= 0; r = rparent[static_cast<std::size_t>(r)]) {
    out.sequence.push_back(r);
    const int e = rentry[static_cast<std::size_t>(r)];
    if (e >= 0) {
      out.edges.push_back(e);
      out.points.push_back(rpoint[static_cast<std::size_t>(r)]);
    }
  }
  if (!backward) {
    std::reverse(out.sequence.begin(), out.sequence.end());
    std::reverse(out.edges.begin(), out.edges.end());
    std::reverse(out.points.begin(), out.points.end());
  }
  const std::size_t origin_choice = static_cast<std::size_t>(
      (backward ? ws_->index_in_g : ws_->index_in_s)[static_cast<std::size_t>(
          backward ? out.sequence.back() : out.sequence.front())] -
      1);
  out.start_index = backward ? target_choice : origin_choice;
  out.goal_index = backward ? origin_choice : target_choice;
  return true;
}

}  // namespace voxroad
