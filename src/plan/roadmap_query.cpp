#include "voxroad/plan/roadmap_query.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <queue>
#include <unordered_map>
#include <utility>

#include "internal/small_buffer.hpp"
#include "plan/query_ends.hpp"
#include "plan/refine_waypoints.hpp"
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

/// One polytope's rows (unit normal, offset) in a packed array.
struct RowSpan {
  const Eigen::Vector4d* first = nullptr;
  int count = 0;
  const Eigen::Vector4d* begin() const { return first; }
  const Eigen::Vector4d* end() const { return first + count; }
  /// The test of HPolytope::contains.
  bool contains(const Vec3& x, double tol = kGeometryTolerance) const {
    for (const Eigen::Vector4d& row : *this) {
      if (row.head<3>().dot(x) > row.w() + tol) return false;
    }
    return true;
  }
};

/// Every region's polytope rows in one array. The query reads these rather than the regions'
/// own matrices, which a roadmap built in the same process has spread over the heap (BC1:
/// queries 20 % slower than on the same roadmap loaded from its file).
class PackedRows {
 public:
  /// The rows of every region or, with `only`, of those regions alone (the others get none).
  explicit PackedRows(const std::vector<Region>& regions, const std::vector<int>* only = nullptr) {
    std::vector<char> wanted;
    if (only) {
      wanted.assign(regions.size(), 0);
      for (const int r : *only) {
        VOXROAD_ASSERT(r >= 0 && static_cast<std::size_t>(r) < regions.size(),
                       "PackedRows: region id out of range");
        wanted[static_cast<std::size_t>(r)] = 1;
      }
    }
    begin_.reserve(regions.size() + 1);
    for (std::size_t r = 0; r < regions.size(); ++r) {
      begin_.push_back(rows_.size());
      if (only && !wanted[r]) continue;
      const HPolytope& poly = regions[r].polytope;
      for (int i = 0; i < poly.rows(); ++i)
        rows_.emplace_back(poly.A()(i, 0), poly.A()(i, 1), poly.A()(i, 2), poly.b()[i]);
    }
    begin_.push_back(rows_.size());
  }
  RowSpan of(int r) const {
    const auto i = static_cast<std::size_t>(r);
    return {rows_.data() + begin_[i], static_cast<int>(begin_[i + 1] - begin_[i])};
  }

 private:
  std::vector<Eigen::Vector4d> rows_;
  std::vector<std::size_t> begin_;  ///< region r owns rows_[begin_[r] .. begin_[r + 1])
};

bool inBoth(const RowSpan& p, const RowSpan& q, const Vec3& x) {
  return p.contains(x) && q.contains(x);
}

/// Narrows [lo, hi] to the part of the line o + t d where n . x <= offset holds (lo > hi:
/// empty). A line parallel to the plane keeps all or nothing.
void clipToRow(const Vec3& n, double offset, const Vec3& o, const Vec3& d, double& lo, double& hi) {
  const double nd = n.dot(d);
  const double slack = offset - n.dot(o);
  if (std::abs(nd) < 1e-15) {
    if (slack < -kGeometryTolerance) hi = -std::numeric_limits<double>::infinity();
  } else if (nd > 0.0) {
    hi = std::min(hi, slack / nd);
  } else {
    lo = std::max(lo, slack / nd);
  }
}

/// Scratch arrays of a polytope pair's rows stay on the stack up to this many rows.
constexpr int kStackRows = 48;

/// Karush-Kuhn-Tucker test for min |x - a| + |x - c| over the rows (unit normal, offset) at a
/// feasible x: the negative gradient is a non-negative combination of the normals of the rows
/// active at x (to 1e-9), and the multipliers times the rows' slacks stay below 1e-8 m (the
/// most x can then be above the optimum, the problem being convex). false when more than three
/// distinct planes are active or their normals are nearly dependent (the caller then keeps
/// enumerating).
bool isSubproblemOptimal(const Eigen::Vector4d* rows, int n, const Vec3& a, const Vec3& c,
                         const Vec3& x) {
  constexpr double kActive = 1e-9;
  constexpr double kResidual = 1e-9;
  constexpr double kMaxGap = 1e-8;
  const Vec3 xa = x - a;
  const Vec3 xc = x - c;
  const double la = xa.norm();
  const double lc = xc.norm();
  if (la < 1e-12 || lc < 1e-12) return true;  // f(x) = |a - c|, the unconstrained minimum
  const Vec3 g = -(xa / la + xc / lc);
  if (g.squaredNorm() < kResidual * kResidual) return true;  // on the segment a -> c
  Vec3 normal[3];
  double slack[3];
  int active = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 ni = rows[i].head<3>();
    const double si = rows[i].w() - ni.dot(x);
    if (si > kActive) continue;
    // A plane both polytopes share (the same face) counts once.
    bool repeated = false;
    for (int k = 0; k < active; ++k)
      repeated |= normal[k].dot(ni) > 1.0 - 1e-12;
    if (repeated) continue;
    if (active == 3) return false;
    slack[active] = si;
    normal[active++] = ni;
  }
  Eigen::Matrix3d basis = Eigen::Matrix3d::Zero();
  for (int k = 0; k < active; ++k)
    basis.col(k) = normal[k];
  Vec3 lambda = Vec3::Zero();
  if (active == 1) {
    lambda.x() = g.dot(normal[0]);
  } else if (active == 2) {
    const Eigen::Matrix2d gram = basis.leftCols<2>().transpose() * basis.leftCols<2>();
    const double det = gram.determinant();
    if (det < 1e-12) return false;
    lambda.head<2>() = gram.inverse() * (basis.leftCols<2>().transpose() * g);
  } else if (active == 3) {
    const double det = basis.determinant();
    if (std::abs(det) < 1e-6) return false;
    lambda = basis.inverse() * g;
  }
  if ((lambda.array() < -kResidual).any()) return false;
  if ((basis * lambda - g).norm() > kResidual) return false;
  // The rows count as active up to kActive of slack; lambda . slack bounds what that costs
  // (large multipliers come with nearly opposite or coplanar normals).
  double gap = 0.0;
  for (int k = 0; k < active; ++k)
    gap += std::abs(lambda[k] * slack[k]);
  return gap <= kMaxGap;
}

/// min |x - a| + |x - c| subject to x in P ∩ Q, from the feasible point x0; exact.
///
/// If the segment a -> c meets P ∩ Q the optimum is |a - c| and the point of that piece nearest
/// to x0 is returned. Otherwise the optimum x* lies on the boundary, in the relative interior of
/// a facet, an edge or at a vertex, and is found among closed-form candidates:
/// - per row (plane): the minimiser over the plane (the plane's crossing with the segment from
///   a to c mirrored to a's side); x* is it when x* lies inside that facet;
/// - per pair of rows (a line u): the minimiser over the line, t* = t_a + (t_c - t_a) r_a /
///   (r_a + r_c) with t the positions along the line and r the distances to it (unrolling the
///   two half-planes around the line), clamped to the line's piece inside P ∩ Q; this covers
///   x* inside an edge and, through the clamp, at a vertex.
/// The feasible candidate of least cost is x* (up to rounding). The search stops early at a
/// candidate that satisfies the optimality conditions (isSubproblemOptimal; sufficient, the
/// problem being convex): the facets are tried first, then the edges of rows active at x0,
/// where the optimum usually stays from one sweep to the next. Never returns a point worse than
/// x0. At most about 100 closed-form candidates for two 7-row polytopes, no LP.
Vec3 solveWaypoint(const RowSpan& p, const RowSpan& q, const Vec3& a, const Vec3& c, const Vec3& x0,
                   bool& on_segment) {
  on_segment = false;
  const auto f = [&](const Vec3& x) { return (x - a).norm() + (x - c).norm(); };
  const int m = p.count + q.count;
  SmallBuffer<Eigen::Vector4d, kStackRows> row_buffer(m);
  Eigen::Vector4d* rows = row_buffer.data();
  std::copy(q.begin(), q.end(), std::copy(p.begin(), p.end(), rows));
  const int n = m;
  // The piece [lo, hi] of the line o + t d inside P ∩ Q (lo > hi: empty).
  const auto clipLine = [&](const Vec3& o, const Vec3& d, double lo, double hi, int skip1,
                            int skip2) {
    for (int i = 0; i < n && lo <= hi; ++i) {
      if (i != skip1 && i != skip2) clipToRow(rows[i].head<3>(), rows[i].w(), o, d, lo, hi);
    }
    return std::make_pair(lo, hi);
  };
  // Fast path: the segment a -> c meets P ∩ Q.
  const Vec3 ac = c - a;
  {
    const auto [lo, hi] = clipLine(a, ac, 0.0, 1.0, -1, -1);
    if (lo <= hi) {
      const double dd = ac.squaredNorm();
      const double s0 = dd > 0.0 ? ac.dot(x0 - a) / dd : 0.0;
      const Vec3 x = a + std::clamp(s0, lo, hi) * ac;
      if (inBoth(p, q, x) && f(x) <= f(x0)) {
        on_segment = true;
        return x;
      }
    }
  }
  Vec3 best = x0;
  double best_f = f(x0);
  const auto offer = [&](const Vec3& x) {
    const double fx = f(x);
    if (fx < best_f && inBoth(p, q, x)) {
      best = x;
      best_f = fx;
      return true;
    }
    return false;
  };
  // Per plane: its minimiser's value, a lower bound of f on the plane and so on every edge in
  // it; an edge whose two planes' bounds are not below the best value so far is skipped.
  SmallBuffer<double, kStackRows> bound_buffer(m);
  double* bound = bound_buffer.data();
  for (int i = 0; i < n; ++i) {
    const Vec3 ni = rows[i].head<3>();
    const double da = ni.dot(a) - rows[i].w();
    const double dc = ni.dot(c) - rows[i].w();
    // Mirror c to a's side; the segment a -> c' crosses the plane at the plane's minimiser.
    const Vec3 cm = (da * dc > 0.0) ? Vec3(c - 2.0 * dc * ni) : c;
    const double dcm = ni.dot(cm) - rows[i].w();
    bound[i] = (cm - a).norm();
    if (std::abs(da - dcm) > 1e-15) offer(a + (da / (da - dcm)) * (cm - a));
  }
  if (isSubproblemOptimal(rows, n, a, c, best)) return best;
  // Rows active at x0 first (their edges usually hold the optimum), then the others; each pair
  // once.
  SmallBuffer<int, kStackRows> rank_buffer(m);
  int* rank = rank_buffer.data();
  int active = 0;
  int inactive = 0;
  for (int i = 0; i < n; ++i) {
    if (rows[i].w() - rows[i].head<3>().dot(x0) <= 1e-7) {
      rank[active++] = i;
    } else {
      rank[n - 1 - inactive++] = i;
    }
  }
  std::reverse(rank + active, rank + n);  // the inactive rows in row order too
  for (int ii = 0; ii < n; ++ii) {
    const int i = rank[ii];
    if (bound[i] >= best_f) continue;
    const Vec3 ni = rows[i].head<3>();
    for (int jj = ii + 1; jj < n; ++jj) {
      const int j = rank[jj];
      if (bound[j] >= best_f) continue;
      const Vec3 nj = rows[j].head<3>();
      Vec3 u = ni.cross(nj);
      const double un = u.norm();
      if (un < 1e-9) continue;  // parallel planes
      u /= un;
      // The point of the line nearest to x0: ni.o = bi, nj.o = bj, u.o = u.x0.
      Eigen::Matrix3d m3;
      m3.row(0) = ni.transpose();
      m3.row(1) = nj.transpose();
      m3.row(2) = u.transpose();
      const Vec3 o = m3.inverse() * Vec3(rows[i].w(), rows[j].w(), u.dot(x0));
      const auto [lo, hi] = clipLine(o, u, -std::numeric_limits<double>::infinity(),
                                     std::numeric_limits<double>::infinity(), i, j);
      if (!(lo <= hi)) continue;
      const double ta = (a - o).dot(u);
      const double tc = (c - o).dot(u);
      const double ra = (a - o - ta * u).norm();
      const double rc = (c - o - tc * u).norm();
      const double t = ra + rc > 1e-15 ? ta + (tc - ta) * ra / (ra + rc) : 0.5 * (ta + tc);
      if (offer(o + std::clamp(t, lo, hi) * u) && isSubproblemOptimal(rows, n, a, c, best))
        return best;
    }
  }
  return best;
}

/// The piece [lo, hi] of o + t d, t in [lo, hi], inside the polytope (lo > hi: empty).
void clipToPolytope(const RowSpan& poly, const Vec3& o, const Vec3& d, double& lo, double& hi) {
  for (int i = 0; i < poly.count && lo <= hi; ++i)
    clipToRow(poly.first[i].head<3>(), poly.first[i].w(), o, d, lo, hi);
}

/// Moves waypoints k..j onto the segment from waypoint k - 1 (or the start) to waypoint j + 1
/// (or the goal), in order along it, when each one's intersection meets the segment; returns
/// false (and changes nothing) otherwise or when the run would not get shorter.
bool straightenRun(const PackedRows& packed, const std::vector<int>& sequence, const Vec3& start,
                   const Vec3& goal, std::size_t k, std::size_t j, std::vector<Vec3>& waypoints) {
  const Vec3 from = k == 0 ? start : waypoints[k - 1];
  const Vec3 to = j + 1 == waypoints.size() ? goal : waypoints[j + 1];
  const Vec3 d = to - from;
  const double dd = d.squaredNorm();
  double old_length = (waypoints[k] - from).norm() + (to - waypoints[j]).norm();
  for (std::size_t i = k; i < j; ++i)
    old_length += (waypoints[i + 1] - waypoints[i]).norm();
  if (!(std::sqrt(dd) < old_length - 1e-12)) return false;
  // Each waypoint's piece [lo_i, hi_i] of the segment; a non-decreasing choice exists iff the
  // running maximum of lo stays below the running minimum of hi taken from the end.
  const std::size_t count = j - k + 1;
  SmallBuffer<double, kStackRows> lo_buffer(static_cast<int>(count));
  SmallBuffer<double, kStackRows> hi_buffer(static_cast<int>(count));
  double* lo = lo_buffer.data();
  double* hi = hi_buffer.data();
  for (std::size_t i = 0; i < count; ++i) {
    lo[i] = i == 0 ? 0.0 : lo[i - 1];
    hi[i] = 1.0;
    clipToPolytope(packed.of(sequence[k + i]), from, d, lo[i], hi[i]);
    clipToPolytope(packed.of(sequence[k + i + 1]), from, d, lo[i], hi[i]);
    if (!(lo[i] <= hi[i])) return false;
  }
  for (std::size_t i = count - 1; i-- > 0;)
    hi[i] = std::min(hi[i], hi[i + 1]);
  // Each waypoint goes to the point of its piece nearest its old position (not to the piece's
  // start: that could put it on its neighbour, where single-waypoint moves stall).
  SmallBuffer<Vec3, kStackRows> moved_buffer(static_cast<int>(count));
  Vec3* moved = moved_buffer.data();
  double t = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double own = dd > 0.0 ? (waypoints[k + i] - from).dot(d) / dd : 0.0;
    t = std::clamp(own, std::max(lo[i], t), hi[i]);
    moved[i] = from + t * d;
    if (!inBoth(packed.of(sequence[k + i]), packed.of(sequence[k + i + 1]), moved[i])) return false;
  }
  std::copy(moved, moved + count, waypoints.begin() + static_cast<std::ptrdiff_t>(k));
  return true;
}

int refine(const PackedRows& packed, const std::vector<int>& sequence, const Vec3& start,
           const Vec3& goal, std::vector<Vec3>& waypoints, const PlannerOptions& options,
           const StopRule* stop) {
  VOXROAD_ASSERT(waypoints.size() + 1 == sequence.size(), "one waypoint per transition");
  const std::size_t n = waypoints.size();
  if (n == 0) return 0;
  double length = pathLength(start, waypoints, goal);
  // settled[k]: waypoint k is its subproblem's answer for its neighbours' current positions, so
  // solving it again would not move it (skipped until a neighbour moves).
  std::vector<char> settled(n, 0);
  // straight[k]: waypoint k's last solve found the segment between its neighbours.
  std::vector<char> straight(n, 0);
  int sweeps = 0;
  for (; sweeps < options.refine_max_sweeps; ++sweeps) {
    if (stop && (*stop)()) break;
    const bool forward = sweeps % 2 == 0;
    for (std::size_t step = 0; step < n; ++step) {
      const std::size_t k = forward ? step : n - 1 - step;
      if (settled[k]) continue;
      const Vec3& a = k == 0 ? start : waypoints[k - 1];
      const Vec3& c = k + 1 == n ? goal : waypoints[k + 1];
      bool on_segment = false;
      const Vec3 moved = solveWaypoint(packed.of(sequence[k]), packed.of(sequence[k + 1]), a, c,
                                       waypoints[k], on_segment);
      straight[k] = on_segment ? 1 : 0;
      settled[k] = 1;
      if (moved != waypoints[k]) {
        waypoints[k] = moved;
        if (k > 0) settled[k - 1] = 0;
        if (k + 1 < n) settled[k + 1] = 0;
      }
    }
    // Runs of two or more waypoints that each lie on the segment between their neighbours: put
    // them all on the segment between the run's two neighbours when every one of their
    // intersections meets it in order (the run then costs exactly that segment's length). This
    // straightens in one step what the sweeps would only smooth a little per sweep.
    for (std::size_t k = 0; k < n;) {
      if (!straight[k]) {
        ++k;
        continue;
      }
      std::size_t j = k;
      while (j + 1 < n && straight[j + 1])
        ++j;
      if (j > k && straightenRun(packed, sequence, start, goal, k, j, waypoints)) {
        for (std::size_t i = k; i <= j; ++i)
          settled[i] = 1;
        if (k > 0) settled[k - 1] = 0;
        if (j + 1 < n) settled[j + 1] = 0;
      }
      k = j + 1;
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

}  // namespace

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

struct RoadmapQuery::Impl {
  /// 32 bytes: the search scans every arc of each expanded region (about 70 on BC1) and
  /// evaluates few, so only what the scan needs is here (the witness is read by edge).
  struct Arc {
    int to;
    int edge;
    /// The intersection of the two regions' grid boxes (which contains the polytopes'
    /// intersection), rounded outwards to float: the search's lower bounds.
    Eigen::Vector3f lo;
    Eigen::Vector3f hi;
  };
  /// The arcs of every region, region r's in arcs[arc_begin[r] .. arc_begin[r + 1]).
  std::vector<Arc> arcs;
  std::vector<std::size_t> arc_begin;
  struct ArcRange {
    const Arc* first;
    const Arc* last;
    const Arc* begin() const { return first; }
    const Arc* end() const { return last; }
    std::size_t size() const { return static_cast<std::size_t>(last - first); }
    const Arc& operator[](std::size_t k) const { return first[k]; }
  };
  ArcRange arcsOf(int r) const {
    const auto i = static_cast<std::size_t>(r);
    return {arcs.data() + arc_begin[i], arcs.data() + arc_begin[i + 1]};
  }
  std::vector<Vec3> witness;              ///< per edge
  std::vector<std::pair<int, int>> ends;  ///< per edge (u, v)
  explicit Impl(const Roadmap& roadmap) : packed(roadmap.regions()), locator(roadmap.locator()) {}
  PackedRows packed;  ///< every region's polytope rows
  RegionLocator locator;
  /// World box of every region's convex grid, which contains its polytope (the six box faces
  /// are among its rows).
  std::vector<AlignedBox> boxes;

  /// HPolytope::contains of region r's polytope, after a test against its box (most points
  /// the shortcut tries are far from the region).
  bool contains(int r, const Vec3& p, double tol = kGeometryTolerance) const {
    const auto i = static_cast<std::size_t>(r);
    const AlignedBox& box = boxes[i];
    // Padded: the box faces and the polytope's face rows may round differently.
    const double pad = tol + 1e-9;
    if ((p.array() < box.lo.array() - pad).any() || (p.array() > box.hi.array() + pad).any())
      return false;
    return packed.of(r).contains(p, tol);
  }

  /// Roadmap::locate with the packed rows (no box test: within tol of the rows a point may lie
  /// further than tol outside the box when a box face was redundant).
  std::vector<int> locate(const Vec3& p, double tol) const {
    std::vector<int> found = locator.candidates(p, tol);
    found.erase(std::remove_if(found.begin(), found.end(),
                               [&](int r) { return !packed.of(r).contains(p, tol); }),
                found.end());
    return found;
  }

  /// An unevaluated arc of an expanded region r, in lazy_pool[lazy_begin[r], lazy_end[r]), a
  /// min-heap (only ~10 % of them are ever evaluated, so sorting them all costs more).
  struct LazyArc {
    double f;  ///< estimate of the arc's f (see the lazy evaluation; not a bound)
    int arc;   ///< index in the region's adjacency
    int to;    ///< the arc's region (kept here: reading the arc again would miss the cache)
    bool operator>(const LazyArc& o) const { return f != o.f ? f > o.f : arc > o.arc; }
  };
  /// An entry of the search's open list.
  struct Item {
    double f;
    int node;
    int from;  ///< region the arc leaves (-1: an evaluated entry)
    int arc;   ///< index of the arc in from's adjacency
    bool operator>(const Item& o) const {
      if (f != o.f) return f > o.f;
      if (node != o.node) return node > o.node;
      if (from != o.from) return from > o.from;
      return arc > o.arc;
    }
  };
  /// The region search's arrays over all regions. Kept between queries: allocating and
  /// zeroing them for each query cost page faults and memory traffic in the order of a tenth
  /// of a BC1 query. One per concurrent query.
  struct Workspace {
    std::vector<double> cost;
    std::vector<int> parent;
    std::vector<int> entry;   ///< entry edge, -1 for a start region
    std::vector<Vec3> point;  ///< entry point
    std::vector<char> closed;
    std::vector<std::size_t> lazy_begin;
    std::vector<std::size_t> lazy_end;
    std::vector<LazyArc> lazy_pool;
    std::vector<Item> open;
    /// Regions whose cost the last search set: cost is infinite and closed 0 everywhere else.
    std::vector<int> touched;
    std::vector<int> index_in_s;   ///< per region, see plan()
    std::vector<int> index_in_g;   ///< per region, see plan()
    std::vector<int> end_regions;  ///< regions of the last query's ends: index_in_* 0 elsewhere
  };
  /// A workspace taken from the idle ones (or a new one) for one query, given back at the end.
  class Lease {
   public:
    explicit Lease(Impl& impl) : impl_(impl) {
      {
        const std::lock_guard<std::mutex> lock(impl_.workspace_mutex);
        if (!impl_.idle.empty()) {
          workspace_ = std::move(impl_.idle.back());
          impl_.idle.pop_back();
          return;
        }
        // Room for every workspace in the pool, so that giving one back cannot throw.
        impl_.idle.reserve(++impl_.workspaces);
      }
      workspace_ = std::make_unique<Workspace>();
    }
    ~Lease() {
      const std::lock_guard<std::mutex> lock(impl_.workspace_mutex);
      impl_.idle.push_back(std::move(workspace_));
    }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Workspace& operator*() const { return *workspace_; }

   private:
    Impl& impl_;
    std::unique_ptr<Workspace> workspace_;
  };
  std::mutex workspace_mutex;
  std::vector<std::unique_ptr<Workspace>> idle;
  std::size_t workspaces = 0;  ///< created so far (idle's capacity is at least this)
};

namespace {

// The roadmap, checked before any member is built from it.
const Roadmap& queryableRoadmap(const Roadmap& roadmap) {
  if (!roadmap.hasGrids()) {
    throwInputError(
        "roadmap query: the roadmap was loaded without its grids "
        "(RoadmapLoadOptions::keep_voxels = false); queries need them");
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
  const auto t0 = Clock::now();
  StopRule stop;
  stop.deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(options.time_limit_s));
  stop.should_stop = &should_stop;
  PlanResult result;
  const Roadmap& rm = roadmap_;
  const double tol = std::min(options.locate_tolerance_m, 0.24 * rm.frame().resolutionM());

  const auto locateIn = [&](const Vec3& p) { return impl_->locate(p, tol); };
  const QueryEnd s = locateQueryEnd(rm, checker_, impl_->locator, locateIn, start, true);
  const QueryEnd g = s.status == PlanStatus::kSolved
                         ? locateQueryEnd(rm, checker_, impl_->locator, locateIn, goal, false)
                         : QueryEnd{};
  result.locate_ms = msSince(t0);
  const auto fail = [&](PlanStatus status, const std::string& message) {
    result.status = status;
    result.message = message;
    result.total_ms = msSince(t0);
    return result;
  };
  if (s.status != PlanStatus::kSolved) return fail(s.status, toString(s.status));
  if (g.status != PlanStatus::kSolved) return fail(g.status, toString(g.status));

  if (!endsShareComponent(rm, s, g)) {
    return fail(PlanStatus::kUnreachable,
                "no region containing the start shares a graph component with one containing "
                "the goal");
  }
  const Impl::Lease lease(*impl_);
  Impl::Workspace& workspace = *lease;
  // index_in_s[r] / index_in_g[r]: 1 + the index of region r in s.regions / g.regions, 0 for
  // other regions (cleared where the previous query of this workspace set them).
  std::vector<int>& index_in_s = workspace.index_in_s;
  std::vector<int>& index_in_g = workspace.index_in_g;
  index_in_s.resize(rm.regions().size(), 0);
  index_in_g.resize(rm.regions().size(), 0);
  for (const int r : workspace.end_regions) {
    index_in_s[static_cast<std::size_t>(r)] = 0;
    index_in_g[static_cast<std::size_t>(r)] = 0;
  }
  workspace.end_regions.assign(s.regions.begin(), s.regions.end());
  workspace.end_regions.insert(workspace.end_regions.end(), g.regions.begin(), g.regions.end());
  for (std::size_t i = 0; i < s.regions.size(); ++i)
    index_in_s[static_cast<std::size_t>(s.regions[i])] = static_cast<int>(i) + 1;
  for (std::size_t i = 0; i < g.regions.size(); ++i)
    index_in_g[static_cast<std::size_t>(g.regions[i])] = static_cast<int>(i) + 1;
  // Joining segments' lengths (zero for an end inside its regions).
  const auto startOffset = [&](std::size_t i) { return (start - s.points[i]).norm(); };
  const auto goalOffset = [&](std::size_t i) { return (goal - g.points[i]).norm(); };
  // Admissible and consistent (times heuristic_weight): every path ends at the goal.
  const double weight = options.heuristic_weight;
  const auto h = [&](const Vec3& x) { return weight * (x - goal).norm(); };

  // Transition point of each edge: its witness, or the refined waypoint of an earlier sequence
  // (alternatives), kept in `overrides` (a few dozen edges: no per-edge array to clear).
  std::unordered_map<int, Vec3> overrides;
  const auto transitionOf = [&](int e) -> const Vec3& {
    if (!overrides.empty()) {
      const auto it = overrides.find(e);
      if (it != overrides.end()) return it->second;
    }
    return impl_->witness[static_cast<std::size_t>(e)];
  };
  const auto overrideTransition = [&](int e, const Vec3& point) { overrides[e] = point; };
  // The edge's transition point moved towards the point of the segment here -> target
  // nearest to it, as far as the intersection of the edge's two polytopes allows (row
  // clipping), then slid along the face(s) that stopped it: at most three moves.
  const auto pulledTransition = [&](const Impl::Arc& arc, int from, const Vec3& here,
                                    const Vec3& target) -> Vec3 {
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
        for (const Eigen::Vector4d& row : impl_->packed.of(reg)) {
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
  };

  /// One region sequence with its transition points and the end points it uses.
  struct Candidate {
    std::vector<int> sequence;
    std::vector<int> edges;
    std::vector<Vec3> points;  ///< one per edge
    std::size_t start_index = 0;
    std::size_t goal_index = 0;
  };
  const auto totalLength = [&](const Candidate& c) {
    return startOffset(c.start_index) +
           pathLength(s.points[c.start_index], c.points, g.points[c.goal_index]) +
           goalOffset(c.goal_index);
  };

  // ---- A* over transition states (exact_transition_search) ---------------------------------
  // State 2e + 0 enters ends[e].second through edge e, 2e + 1 enters ends[e].first; state
  // 2E + i is start region i; state 2E + S is the goal.
  const std::size_t edge_count = impl_->witness.size();
  const std::size_t first_start = 2 * edge_count;
  const std::size_t goal_state = first_start + s.regions.size();
  const auto regionOf = [&](std::size_t state) {
    if (state >= first_start) return s.regions[state - first_start];
    const auto& e = impl_->ends[state / 2];
    return state % 2 == 0 ? e.second : e.first;
  };
  const auto pointOf = [&](std::size_t state) -> const Vec3& {
    return state >= first_start ? s.points[state - first_start]
                                : transitionOf(static_cast<int>(state / 2));
  };
  std::vector<double> cost;
  std::vector<std::size_t> parent;
  std::vector<char> closed;
  const auto searchEdges = [&](Candidate& out) {
    const auto ts = Clock::now();
    cost.assign(goal_state + 1, std::numeric_limits<double>::infinity());
    parent.resize(goal_state + 1);
    closed.assign(goal_state + 1, 0);
    using Item = std::pair<double, std::size_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
    for (std::size_t i = 0; i < s.regions.size(); ++i) {
      cost[first_start + i] = startOffset(i);
      parent[first_start + i] = first_start + i;
      open.emplace(cost[first_start + i] + h(s.points[i]), first_start + i);
    }
    std::size_t goal_choice = 0;
    bool found = false;
    std::size_t pops = 0;
    while (!open.empty()) {
      const std::size_t state = open.top().second;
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
      const int gi = index_in_g[static_cast<std::size_t>(region)];
      if (gi > 0) {
        const auto i = static_cast<std::size_t>(gi - 1);
        const double c = base + (g.points[i] - here).norm() + goalOffset(i);
        if (c < cost[goal_state]) {
          cost[goal_state] = c;
          parent[goal_state] = state;
          goal_choice = i;
          open.emplace(c, goal_state);
        }
      }
      const int via = state >= first_start ? -1 : static_cast<int>(state / 2);
      for (const Impl::Arc& arc : impl_->arcsOf(region)) {
        if (arc.edge == via) continue;
        const auto& e = impl_->ends[static_cast<std::size_t>(arc.edge)];
        const std::size_t next =
            2 * static_cast<std::size_t>(arc.edge) + (arc.to == e.second ? 0 : 1);
        if (closed[next]) continue;
        const Vec3& there = transitionOf(arc.edge);
        const double c = base + (there - here).norm();
        if (c < cost[next]) {
          cost[next] = c;
          parent[next] = state;
          open.emplace(c + h(there), next);
        }
      }
    }
    result.search_ms += msSince(ts);
    result.search_expansions += static_cast<long long>(pops);
    if (!found) return false;
    std::vector<std::size_t> chain;
    for (std::size_t state = parent[goal_state];; state = parent[state]) {
      chain.push_back(state);
      if (parent[state] == state) break;
    }
    std::reverse(chain.begin(), chain.end());
    out = Candidate{};
    for (const std::size_t st : chain) {
      out.sequence.push_back(regionOf(st));
      if (st < first_start) {
        out.edges.push_back(static_cast<int>(st / 2));
        out.points.push_back(pointOf(st));
      }
    }
    out.start_index = chain.front() - first_start;
    out.goal_index = goal_choice;
    return true;
  };

  // ---- region-level A* (the default) --------------------------------------------------------
  // One state per region, entered at the transition point of the edge it was first reached
  // through; with pull_transitions that point is moved towards the straight line to the goal.
  const std::size_t region_count = rm.regions().size();
  // Sized once per workspace; every search resets cost and closed where the previous one set
  // them, and writes the others before it reads them.
  workspace.cost.resize(region_count + 1, std::numeric_limits<double>::infinity());
  workspace.parent.resize(region_count + 1);
  workspace.entry.resize(region_count + 1);
  workspace.point.resize(region_count);
  workspace.closed.resize(region_count + 1, 0);
  workspace.lazy_begin.resize(region_count);
  workspace.lazy_end.resize(region_count);
  std::vector<double>& rcost = workspace.cost;
  std::vector<int>& rparent = workspace.parent;
  std::vector<int>& rentry = workspace.entry;
  std::vector<Vec3>& rpoint = workspace.point;
  std::vector<char>& rclosed = workspace.closed;
  std::vector<int>& touched = workspace.touched;
  using LazyArc = Impl::LazyArc;
  using Item = Impl::Item;
  std::vector<LazyArc>& lazy_pool = workspace.lazy_pool;
  std::vector<std::size_t>& lazy_begin = workspace.lazy_begin;
  std::vector<std::size_t>& lazy_end = workspace.lazy_end;
  // backward: from the goal's regions to the start's (a different sequence is often found,
  // since entry points depend on the direction); the candidate is returned start to goal.
  const auto searchRegions = [&](Candidate& out, bool backward) {
    const auto ts = Clock::now();
    const QueryEnd& from = backward ? g : s;
    const Vec3& from_point = backward ? goal : start;
    const std::vector<int>& target_index = backward ? index_in_s : index_in_g;
    const QueryEnd& to = backward ? s : g;
    const Vec3& target = backward ? start : goal;
    // Only the regions an earlier search reached have a cost or a closed flag to clear.
    for (const int r : touched) {
      rcost[static_cast<std::size_t>(r)] = std::numeric_limits<double>::infinity();
      rclosed[static_cast<std::size_t>(r)] = 0;
    }
    touched.clear();
    const auto setCost = [&](std::size_t r, double c) {
      if (rcost[r] == std::numeric_limits<double>::infinity())
        touched.push_back(static_cast<int>(r));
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
    std::vector<Item>& open = workspace.open;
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
    const int goal_node = static_cast<int>(region_count);
    const auto hTo = [&](const Vec3& x) { return weight * (x - target).norm(); };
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
        const Impl::Arc& arc = impl_->arcsOf(item.from)[static_cast<std::size_t>(item.arc)];
        const Vec3& here = rpoint[p];
        const Vec3 there = options.pull_transitions ? pulledTransition(arc, item.from, here, target)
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
      if (++pops % 256 == 0 && stop()) break;
      const Vec3 here = rpoint[static_cast<std::size_t>(r)];
      const double base = rcost[static_cast<std::size_t>(r)];
      const int ti = target_index[static_cast<std::size_t>(r)];
      if (ti > 0) {
        const auto i = static_cast<std::size_t>(ti - 1);
        const double c = base + (to.points[i] - here).norm() + (target - to.points[i]).norm();
        if (c < rcost[region_count]) {
          setCost(region_count, c);
          rparent[region_count] = r;
          target_choice = i;
          push({c, goal_node, -1, -1});
        }
      }
      const Impl::ArcRange arcs = impl_->arcsOf(r);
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
        if (f >= rcost[region_count]) continue;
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
    result.search_ms += msSince(ts);
    result.search_expansions += static_cast<long long>(pops);
    if (!found) return false;
    // Collected from the target back to the origin, i.e. start to goal when backward.
    out = Candidate{};
    for (int r = rparent[region_count]; r >= 0; r = rparent[static_cast<std::size_t>(r)]) {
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
    const std::size_t origin_choice =
        static_cast<std::size_t>((backward ? index_in_g : index_in_s)[static_cast<std::size_t>(
                                     backward ? out.sequence.back() : out.sequence.front())] -
                                 1);
    out.start_index = backward ? target_choice : origin_choice;
    out.goal_index = backward ? origin_choice : target_choice;
    return true;
  };
  bool first_backward = false;  // the region-level search of round 0 runs from the goal
  const auto searchChosen = [&](Candidate& out) {
    return options.exact_transition_search ? searchEdges(out) : searchRegions(out, first_backward);
  };

  // ---- assemble and validate -------------------------------------------------------------------
  const auto assemble = [&](const Candidate& c) {
    result.waypoints.clear();
    result.regions.clear();
    if (s.joined) {
      result.waypoints.push_back(start);
      result.regions.push_back(-1);
    }
    result.waypoints.push_back(s.points[c.start_index]);
    for (std::size_t k = 0; k < c.points.size(); ++k) {
      result.waypoints.push_back(c.points[k]);
      result.regions.push_back(c.sequence[k]);
    }
    result.waypoints.push_back(g.points[c.goal_index]);
    result.regions.push_back(c.sequence.back());
    if (g.joined) {
      result.waypoints.push_back(goal);
      result.regions.push_back(-1);
    }
    for (std::size_t k = 0; k + 1 < result.waypoints.size(); ++k) {
      const int r = result.regions[k];
      if (r >= 0) {
        const RowSpan poly = impl_->packed.of(r);
        if (!poly.contains(result.waypoints[k]) || !poly.contains(result.waypoints[k + 1]))
          return false;
      }
      if (!checker_.segmentIsFree(result.waypoints[k], result.waypoints[k + 1])) return false;
    }
    return true;
  };
  const auto finish = [&]() {
    result.length_m = 0.0;
    for (std::size_t k = 0; k + 1 < result.waypoints.size(); ++k)
      result.length_m += (result.waypoints[k + 1] - result.waypoints[k]).norm();
    result.status = PlanStatus::kSolved;
    result.total_ms = msSince(t0);
    return result;
  };

  // Straight line: walk the segment a -> b through the regions, from `first` (the regions
  // holding a), each time taking the region at the current point that contains the longest
  // further piece of it. Returns the parameter in [0, 1] where it stopped; 1: the segment lies
  // in the regions of `sequence` (exit points in `exits`). From the start to the goal, that
  // straight segment (the shortest possible path) needs no search.
  const auto walkStraight = [&](const std::vector<int>& first, const Vec3& a, const Vec3& b,
                                std::vector<int>& sequence, std::vector<Vec3>& exits) {
    const Vec3 d = b - a;
    sequence.clear();
    exits.clear();
    double t = 0.0;
    for (int step = 0; step < 256; ++step) {
      const Vec3 here = a + t * d;
      const std::vector<int> candidates = step == 0 ? first : impl_->locate(here, tol);
      double best_t = t;
      int best_r = -1;
      for (const int r : candidates) {
        double entry_t = -std::numeric_limits<double>::infinity();
        double exit_t = 1.0;
        clipToPolytope(impl_->packed.of(r), a, d, entry_t, exit_t);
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
  };
  // The straight segment start -> goal as a candidate, when the walk covers it.
  double forward_reach = 0.0;
  const auto straightCandidate = [&](Candidate& out) {
    if (s.joined || g.joined) return false;
    out = Candidate{};
    forward_reach = walkStraight(s.regions, start, goal, out.sequence, out.points);
    if (forward_reach < 1.0) return false;
    const int gi = index_in_g[static_cast<std::size_t>(out.sequence.back())];
    if (gi == 0) return false;
    out.edges.assign(out.points.size(), -1);
    out.start_index =
        static_cast<std::size_t>(index_in_s[static_cast<std::size_t>(out.sequence[0])] - 1);
    out.goal_index = static_cast<std::size_t>(gi - 1);
    return true;
  };
  {
    const auto ts = Clock::now();
    Candidate straight;
    const bool walked = straightCandidate(straight);
    result.search_ms += msSince(ts);
    if (walked) {
      result.unrefined_length_m = totalLength(straight);
      const auto tv = Clock::now();
      const bool valid = assemble(straight);
      result.validate_ms = msSince(tv);
      if (valid) return finish();
    }
    // A search floods the free space in front of obstacles near its target (there the
    // heuristic is low but the way round is long), so it runs from the end whose straight view
    // of the other end is blocked sooner: measured by the same walk from the goal.
    if (options.choose_direction && !options.exact_transition_search && !s.joined && !g.joined) {
      const auto tw = Clock::now();
      std::vector<int> sequence;
      std::vector<Vec3> exits;
      first_backward = walkStraight(g.regions, goal, start, sequence, exits) < forward_reach;
      result.search_ms += msSince(tw);
    }
  }

  Candidate first;
  if (!searchChosen(first)) return fail(PlanStatus::kTimeout, "time limit before a path");
  Candidate best = first;
  double best_length = totalLength(first);
  result.unrefined_length_m = best_length;
  // Shortcut through one region: when a region contains two path points P_i and P_j (j > i + 1;
  // P_0 the start point, then the transitions, then the goal point), the regions between them
  // are replaced by it — the segment P_i -> P_j lies in it, so the path only gets shorter.
  // Greedy: the farthest P_j for each i, in one pass; returns whether anything changed.
  const auto shortcut = [&](Candidate& c) {
    std::vector<Vec3> pts;
    pts.push_back(s.points[c.start_index]);
    pts.insert(pts.end(), c.points.begin(), c.points.end());
    pts.push_back(g.points[c.goal_index]);
    const std::size_t m = c.sequence.size();  // segments; pts has m + 1 points
    Candidate out;
    out.start_index = c.start_index;
    out.goal_index = c.goal_index;
    bool changed = false;
    std::size_t i = 0;
    while (i < m) {
      int region = c.sequence[i];
      std::size_t j = i + 1;
      for (const int r : impl_->locate(pts[i], tol)) {
        if (i == 0 && (s.joined || index_in_s[static_cast<std::size_t>(r)] == 0)) continue;
        for (std::size_t k = m; k > j; --k) {
          if (k == m && (g.joined || index_in_g[static_cast<std::size_t>(r)] == 0)) continue;
          if (impl_->contains(r, pts[k])) {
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
              static_cast<std::size_t>(index_in_s[static_cast<std::size_t>(region)] - 1);
        if (j == m)
          out.goal_index =
              static_cast<std::size_t>(index_in_g[static_cast<std::size_t>(region)] - 1);
      }
      out.sequence.push_back(region);
      if (j < m) {
        out.points.push_back(pts[j]);
        int edge = -1;
        for (const Impl::Arc& arc : impl_->arcsOf(region)) {
          if (arc.to == c.sequence[j]) edge = arc.edge;
        }
        out.edges.push_back(edge);
      }
      i = j;
    }
    if (changed) c = std::move(out);
    return changed;
  };

  // Round 0 refines the first sequence; round 1 (region search) the search in the other direction;
  // later rounds re-search with every refined transition point so far as the edges' costs.
  std::vector<std::vector<int>> tried;
  Candidate current = first;
  for (int round = 0; round <= options.alternatives; ++round) {
    if (round > 0) {
      if (stop()) break;
      const bool other_direction = round == 1 && !options.exact_transition_search;
      if (!(other_direction ? searchRegions(current, !first_backward) : searchChosen(current)))
        break;
      if (std::find(tried.begin(), tried.end(), current.sequence) != tried.end()) {
        if (other_direction) continue;
        break;
      }
    }
    tried.push_back(current.sequence);
    const auto tr = Clock::now();
    result.refine_sweeps += refine(impl_->packed, current.sequence, s.points[current.start_index],
                                   g.points[current.goal_index], current.points, options, &stop);
    for (int pass = 0; pass < 4 && !stop() && shortcut(current); ++pass) {
      result.refine_sweeps += refine(impl_->packed, current.sequence, s.points[current.start_index],
                                     g.points[current.goal_index], current.points, options, &stop);
    }
    result.refine_ms += msSince(tr);
    ++result.sequences_tried;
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
  result.validate_ms = msSince(tv);
  if (!ok) {
    result.waypoints.clear();
    result.regions.clear();
    return fail(PlanStatus::kValidationFailed, "every candidate path failed the segment check");
  }
  return finish();
}

PlanResult planPath(const Roadmap& roadmap, const Vec3& start, const Vec3& goal,
                    const PlannerOptions& options) {
  options.validate();
  return RoadmapQuery(roadmap).plan(start, goal, options);
}

int refineWaypoints(const std::vector<Region>& regions, const std::vector<int>& sequence,
                    const Vec3& start, const Vec3& goal, std::vector<Vec3>& waypoints,
                    const PlannerOptions& options) {
  options.validate();
  // Only the sequence's regions are read: packing the whole roadmap would cost more than the
  // refinement on a large map.
  return refine(PackedRows(regions, &sequence), sequence, start, goal, waypoints, options, nullptr);
}

}  // namespace voxroad
