// Internal: the small dense LP behind HPolytope (Chebyshev centre, intersection, redundancy).
#pragma once

#include <Eigen/Core>

namespace voxroad {

/// Small dense linear programs: maximise c . x subject to A x <= b, x in R^d, d <= 4.
/// Deterministic. Used by HPolytope and tested on its own.
///
/// Method: dual simplex ("vertex walking") on a basis of d active rows, started from the
/// artificial bounds |x_k| <= M with M = 1e7 * max(1, |b|_inf) (after scaling every row to unit
/// length). The most violated row enters; after a run of degenerate pivots the solver switches
/// to Bland's rule, which cannot cycle. A row counts as violated when its distance exceeds
/// 1e-12 * max(1, |b|_inf) plus a rounding allowance of 1e-14 * |x|_inf.
namespace lp {
enum class Status {
  kOptimal,     ///< x is an optimal point.
  kInfeasible,  ///< No x satisfies A x <= b (within |x_k| <= M).
  kUnbounded,   ///< The objective grows without bound (or past the artificial bound M).
};
struct Result {
  Status status = Status::kInfeasible;
  /// First d entries are the solution. For kUnbounded: a feasible point on the artificial
  /// bounds, far along an improving direction. For kInfeasible: zero.
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  double value = 0.0;  ///< c . x (0 for kInfeasible).
};
/// @param A m x d, one constraint per row (d = c.size(), 1 <= d <= 4); @param b size m;
/// @param c objective.
/// Rows of A with a zero (relative to the longest row) normal are checked for `0 <= b_i` and
/// otherwise ignored. Size mismatches are rejected by an assertion.
Result maximise(const Eigen::Ref<const Eigen::MatrixXd>& A,
                const Eigen::Ref<const Eigen::VectorXd>& b,
                const Eigen::Ref<const Eigen::VectorXd>& c);
}  // namespace lp

}  // namespace voxroad
