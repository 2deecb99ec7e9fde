// Internal: the pieces of a roadmap query shared by its units (docs/planning.md): timing and the
// stop rule, the packed polytope rows, and the refinement of a region sequence.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <functional>
#include <vector>

#include "voxroad/decomp/region.hpp"
#include "voxroad/error.hpp"
#include "voxroad/plan/roadmap_query.hpp"

namespace voxroad {

using Clock = std::chrono::steady_clock;

inline double msSince(Clock::time_point t0) {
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

inline double pathLength(const Vec3& start, const std::vector<Vec3>& inner, const Vec3& goal) {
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
  /// The rows of every region or, with `only`, of those regions alone (the others get none);
  /// `extra` rows are appended to every region's.
  explicit PackedRows(const std::vector<Region>& regions, const std::vector<int>* only = nullptr,
                      const std::vector<Eigen::Vector4d>& extra = {}) {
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
      rows_.insert(rows_.end(), extra.begin(), extra.end());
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

/// Karush-Kuhn-Tucker test for min |x - a| + |x - c| over `rows` (n of them: unit normal,
/// offset) at a feasible x: the negative gradient of the sum is a non-negative combination of
/// the normals of the rows active at x (slack at most 1e-9 m), to 1e-9, with the multipliers
/// times those rows' slacks at most 1e-8 m in all (then f(x) exceeds the minimum by at most
/// about 1e-8 m plus 1e-9 times the polytope's diameter, the problem being convex). The
/// multipliers are sought on all the active normals when they are at most three and
/// independent, and otherwise on every subset of one, two or three of them (Caratheodory:
/// in R^3 a vector in the cone of k vectors is in the cone of at most three independent ones of
/// them); e.g. two faces and a chamfer through the line where they meet, three normals in one
/// plane. false when more than six distinct planes are active or no combination fits (up to
/// the determinant thresholds: a missed certificate only costs the enumeration).
bool isSubproblemOptimal(const Eigen::Vector4d* rows, int n, const Vec3& a, const Vec3& c,
                         const Vec3& x);

/// The piece [lo, hi] of o + t d, t in [lo, hi], inside the polytope (lo > hi: empty).
void clipToPolytope(const RowSpan& poly, const Vec3& o, const Vec3& d, double& lo, double& hi);

/// Shortens the path start -> waypoints -> goal through `sequence` (region ids, rows in
/// `packed`), with waypoint k kept in the intersection of regions sequence[k] and
/// sequence[k + 1]: block-coordinate descent with exact closed-form subproblems, runs of
/// collinear waypoints straightened in one step. Stops at options.refine_tolerance_m,
/// options.refine_max_sweeps or `stop` (may be null). @returns the number of sweeps run.
int refine(const PackedRows& packed, const std::vector<int>& sequence, const Vec3& start,
           const Vec3& goal, std::vector<Vec3>& waypoints, const PlannerOptions& options,
           const StopRule* stop);

/// refine() on `regions` without a stop rule (options validated), for tests against brute
/// force.
int refineWaypoints(const std::vector<Region>& regions, const std::vector<int>& sequence,
                    const Vec3& start, const Vec3& goal, std::vector<Vec3>& waypoints,
                    const PlannerOptions& options);

}  // namespace voxroad
