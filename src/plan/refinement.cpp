#include "plan/refinement.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>

#include "internal/small_buffer.hpp"

namespace voxroad {

namespace {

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

constexpr double kKktResidual = 1e-9;

/// Whether g, the negative gradient of f, is a non-negative combination of the normals
/// picked[0 .. size) alone (to kKktResidual; at most three, linearly independent to the
/// tests below), with the multipliers times the rows' slacks at most 1e-8 m in all.
bool multipliersFit(const Vec3* normal, const double* slack, const int* picked, int size,
                    const Vec3& g) {
  constexpr double kMaxGap = 1e-8;
  Eigen::Matrix3d basis = Eigen::Matrix3d::Zero();
  for (int k = 0; k < size; ++k)
    basis.col(k) = normal[picked[k]];
  Vec3 lambda = Vec3::Zero();
  if (size == 1) {
    lambda.x() = g.dot(basis.col(0));
  } else if (size == 2) {
    const Eigen::Matrix2d gram = basis.leftCols<2>().transpose() * basis.leftCols<2>();
    const double det = gram.determinant();
    if (det < 1e-12) return false;
    lambda.head<2>() = gram.inverse() * (basis.leftCols<2>().transpose() * g);
  } else if (size == 3) {
    const double det = basis.determinant();
    if (std::abs(det) < 1e-6) return false;
    lambda = basis.inverse() * g;
  }
  if ((lambda.array() < -kKktResidual).any()) return false;
  if ((basis * lambda - g).norm() > kKktResidual) return false;
  // The rows count as active up to 1e-9 m of slack; lambda . slack bounds what that costs
  // (large multipliers come with nearly opposite or coplanar normals).
  double gap = 0.0;
  for (int k = 0; k < size; ++k)
    gap += std::abs(lambda[k] * slack[picked[k]]);
  return gap <= kMaxGap;
}

}  // namespace

bool isSubproblemOptimal(const Eigen::Vector4d* rows, int n, const Vec3& a, const Vec3& c,
                         const Vec3& x) {
  constexpr double kActive = 1e-9;
  constexpr int kMaxActive = 6;
  const Vec3 xa = x - a;
  const Vec3 xc = x - c;
  const double la = xa.norm();
  const double lc = xc.norm();
  if (la < 1e-12 || lc < 1e-12) return true;  // f(x) = |a - c|, the unconstrained minimum
  const Vec3 g = -(xa / la + xc / lc);
  if (g.squaredNorm() < kKktResidual * kKktResidual) return true;  // on the segment a -> c
  Vec3 normal[kMaxActive];
  double slack[kMaxActive] = {};
  for (Vec3& v : normal)
    v.setZero();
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
    if (active == kMaxActive) return false;
    slack[active] = si;
    normal[active++] = ni;
  }
  constexpr int kAll[3] = {0, 1, 2};
  if (active <= 3 && multipliersFit(normal, slack, kAll, active, g)) return true;
  // Then the proper subsets: in exact arithmetic they cannot fit where independent normals
  // failed, but near the determinants' thresholds they can, and a few fits of three vectors
  // cost less than the enumeration they may save.
  const int subsets = std::min(active - (active <= 3 ? 1 : 0), 3);
  for (int size = 1; size <= subsets; ++size) {
    int picked[3] = {0, 1, 2};
    while (true) {
      if (multipliersFit(normal, slack, picked, size, g)) return true;
      // The next subset of this size in lexicographic order.
      int k = size - 1;
      while (k >= 0 && picked[k] == active - size + k)
        --k;
      if (k < 0) break;
      ++picked[k];
      for (int j = k + 1; j < size; ++j)
        picked[j] = picked[j - 1] + 1;
    }
  }
  return false;
}

namespace {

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
/// problem being convex): the candidate of the facet or edge that x0 lies on is tried first
/// (the optimum usually stays there from one sweep to the next), then the facets, then the
/// edges of rows active at x0, then the rest. Never returns a point worse than x0. At most
/// about 100 closed-form candidates for two 7-row polytopes, no LP.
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
  // The minimiser over row i's plane (false: none, a parallel to the plane) and its value,
  // a lower bound of f on the plane and so on every edge in it.
  const auto facetCandidate = [&](int i, Vec3& x, double& value) {
    const Vec3 ni = rows[i].head<3>();
    const double da = ni.dot(a) - rows[i].w();
    const double dc = ni.dot(c) - rows[i].w();
    // Mirror c to a's side; the segment a -> c' crosses the plane at the plane's minimiser.
    const Vec3 cm = (da * dc > 0.0) ? Vec3(c - 2.0 * dc * ni) : c;
    const double dcm = ni.dot(cm) - rows[i].w();
    value = (cm - a).norm();
    if (!(std::abs(da - dcm) > 1e-15)) return false;
    x = a + (da / (da - dcm)) * (cm - a);
    return true;
  };
  // The minimiser over the line where the planes of rows i and j meet, clamped to the line's
  // piece inside P ∩ Q (false: parallel planes or no such piece).
  const auto edgeCandidate = [&](int i, int j, Vec3& x) {
    const Vec3 ni = rows[i].head<3>();
    const Vec3 nj = rows[j].head<3>();
    Vec3 u = ni.cross(nj);
    const double un = u.norm();
    if (un < 1e-9) return false;  // parallel planes
    u /= un;
    // The point of the line nearest to x0: ni.o = bi, nj.o = bj, u.o = u.x0.
    Eigen::Matrix3d m3;
    m3.row(0) = ni.transpose();
    m3.row(1) = nj.transpose();
    m3.row(2) = u.transpose();
    const Vec3 o = m3.inverse() * Vec3(rows[i].w(), rows[j].w(), u.dot(x0));
    const auto [lo, hi] = clipLine(o, u, -std::numeric_limits<double>::infinity(),
                                   std::numeric_limits<double>::infinity(), i, j);
    if (!(lo <= hi)) return false;
    const double ta = (a - o).dot(u);
    const double tc = (c - o).dot(u);
    const double ra = (a - o - ta * u).norm();
    const double rc = (c - o - tc * u).norm();
    const double t = ra + rc > 1e-15 ? ta + (tc - ta) * ra / (ra + rc) : 0.5 * (ta + tc);
    x = o + std::clamp(t, lo, hi) * u;
    return true;
  };
  // Warm start: between sweeps the optimum usually stays on the facet or the edge that x0
  // lies on, so that one's candidate is tried first.
  {
    const auto samePlane = [&](int i, int j) {
      return rows[i].head<3>().dot(rows[j].head<3>()) > 1.0 - 1e-12;
    };
    // The distinct planes through x0, counted up to three (a vertex: no warm candidate).
    int on[2] = {-1, -1};
    int planes = 0;
    for (int i = 0; i < n && planes <= 2; ++i) {
      if (rows[i].w() - rows[i].head<3>().dot(x0) > 1e-7) continue;
      // A plane both polytopes share counts once.
      if ((planes >= 1 && samePlane(on[0], i)) || (planes == 2 && samePlane(on[1], i))) continue;
      if (planes < 2) on[planes] = i;
      ++planes;
    }
    Vec3 x;
    double value = 0.0;
    const bool found = planes == 1   ? facetCandidate(on[0], x, value)
                       : planes == 2 ? edgeCandidate(on[0], on[1], x)
                                     : false;
    if (found && offer(x) && isSubproblemOptimal(rows, n, a, c, best)) return best;
  }
  // Per plane: its minimiser, and its value as a bound; an edge whose two planes' bounds are
  // not below the best value so far is skipped.
  SmallBuffer<double, kStackRows> bound_buffer(m);
  double* bound = bound_buffer.data();
  for (int i = 0; i < n; ++i) {
    Vec3 x;
    if (facetCandidate(i, x, bound[i])) offer(x);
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
    for (int jj = ii + 1; jj < n; ++jj) {
      const int j = rank[jj];
      if (bound[j] >= best_f) continue;
      Vec3 x;
      if (edgeCandidate(i, j, x) && offer(x) && isSubproblemOptimal(rows, n, a, c, best))
        return best;
    }
  }
  return best;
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

}  // namespace

void clipToPolytope(const RowSpan& poly, const Vec3& o, const Vec3& d, double& lo, double& hi) {
  for (int i = 0; i < poly.count && lo <= hi; ++i)
    clipToRow(poly.first[i].head<3>(), poly.first[i].w(), o, d, lo, hi);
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

int refineWaypoints(const std::vector<Region>& regions, const std::vector<int>& sequence,
                    const Vec3& start, const Vec3& goal, std::vector<Vec3>& waypoints,
                    const PlannerOptions& options) {
  options.validate();
  // Only the sequence's regions are read: packing the whole roadmap would cost more than the
  // refinement on a large map.
  return refine(PackedRows(regions, &sequence), sequence, start, goal, waypoints, options, nullptr);
}

}  // namespace voxroad
