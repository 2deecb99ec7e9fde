/// @file
/// Internal dense LP kernel shared by lp::maximise and HPolytope (not installed).
///
/// Dual simplex on a basis of D active rows out of n real rows plus 2D artificial bounds
/// |x_k| <= M. Every iteration refactors the D x D basis from scratch (fixed-size Eigen, no heap),
/// which keeps rounding from accumulating across pivots.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <vector>

#include "geometry/lp.hpp"
#include "internal/small_buffer.hpp"
#include "voxroad/error.hpp"
#include "voxroad/geometry/hpolytope.hpp"

namespace voxroad::lp::detail {

/// A row counts as violated when a . x - b exceeds kFeasibilityRel * max(1, |b|_inf) +
/// kRoundoffRel * |x|_inf. Rows are unit length, so both are distances. The first term (a few
/// thousand ulps of the data) absorbs the rounding of x for reasonably conditioned bases and is
/// far below kGeometryTolerance in local frames; the second (~50 ulps of x) covers the rounding
/// of a . x at vertices far out on the artificial bounds without hiding real violations there.
inline constexpr double kFeasibilityRel = 1e-12;
inline constexpr double kRoundoffRel = 1e-14;

/// Smallest pivot-column entry accepted by the ratio test. Pivoting replaces a basis row and
/// multiplies the basis determinant by this entry, so tiny pivots would make it near-singular.
inline constexpr double kPivotTolerance = 1e-9;

/// Dual multipliers below this times |c|_inf count as zero (rounding of B^-T c).
inline constexpr double kDualRel = 1e-12;

/// The artificial bounds use M = this times max(1, |b|_inf): far outside any feasible set of
/// interest, while M * epsilon stays ~1e-9 of the problem scale.
inline constexpr double kArtificialBoundFactor = 1e7;

/// Consecutive degenerate (zero-step) pivots, per dimension, after which the solver switches
/// to Bland's rule for good. A few are normal: artificial rows with zero multiplier leave
/// through zero steps right after the start.
inline constexpr int kDegeneratePivotsPerDim = 3;

/// Two unit rows count as duplicates when their dot product is at least 1 - kParallelRel (an
/// angle below ~1e-7 rad) and the entering one is violated by at most kDuplicateRel times
/// max(1, |b|_inf) beyond the feasibility tolerance.
inline constexpr double kParallelRel = 1e-14;
inline constexpr double kDuplicateRel = 1e-9;
/// States of a row in the duplicate filter.
inline constexpr char kSkipped = 1;
inline constexpr char kNeverSkip = 2;

/// Iteration cap per row. Bland's rule terminates long before it; reaching it is a bug.
inline constexpr int kMaxIterationsPerRow = 50;

/// Problems with up to this many rows (artificial ones included) keep the basis membership
/// flags on the stack.
inline constexpr int kStackMembership = 256;

using voxroad::SmallBuffer;

/// Solves max c . x s.t. a_i . x <= b_i (i < n), x in R^D.
///
/// @param a n x D row-major; rows must have (close to) unit length, which makes violations
///        distances and lets one tolerance serve every row.
/// @param warmBasis optional D row indices (real rows 0..n-1, artificial rows n + 2k for
///        x_k <= M and n + 2k + 1 for -x_k <= M) forming a dual-feasible basis, i.e.
///        c = B^T lambda with lambda >= 0. Ignored if singular or not dual feasible.
template <int D>
Result solve(const double* a, const double* b, int n, const Eigen::Matrix<double, D, 1>& c,
             const int* warmBasis = nullptr) {
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  double dataScale = 1.0;
  for (int i = 0; i < n; ++i) {
    dataScale = std::max(dataScale, std::abs(b[i]));
  }
  const double bigM = kArtificialBoundFactor * dataScale;
  const double dualTol = kDualRel * c.cwiseAbs().maxCoeff();
  const int total = n + 2 * D;

  // Row `index` of the extended system; returns its right-hand side.
  const auto loadRow = [&](int index, Vec& row) -> double {
    if (index < n) {
      row = Eigen::Map<const Vec>(a + static_cast<std::ptrdiff_t>(D) * index);
      return b[index];
    }
    const int art = index - n;
    row.setZero();
    row[art / 2] = (art % 2 == 0) ? 1.0 : -1.0;
    return bigM;
  };

  Mat B;
  Vec bB;
  Vec row;
  const auto loadBasis = [&](const int* basis) {
    for (int k = 0; k < D; ++k) {
      bB[k] = loadRow(basis[k], row);
      B.row(k) = row.transpose();
    }
  };

  // The basis and its membership flags (so that the scan skips active rows at one load each).
  // Without a usable warm start: x_k <= M or -x_k <= M by the sign of c_k, multipliers |c_k|.
  int basis[D];
  SmallBuffer<char, kStackMembership> inBasis(total);
  // Duplicate rows: a violated row with the normal of an active row and an offset within
  // rounding of it would swap with that row forever (equal x, each violated by rounding when
  // the other is active). It is skipped instead; at the optimum every skipped row is
  // re-checked with kDuplicateRel and, if really violated, restored for good.
  SmallBuffer<char, kStackMembership> skipped(total);
  std::fill(skipped.data(), skipped.data() + total, static_cast<char>(0));
  const auto startBasis = [&](const int* start) {
    std::fill(inBasis.data(), inBasis.data() + total, 0);
    for (int k = 0; k < D; ++k) {
      basis[k] = start != nullptr ? start[k] : n + 2 * k + (c[k] < 0.0 ? 1 : 0);
      inBasis[basis[k]] = 1;
    }
  };
  bool checkWarmStart = warmBasis != nullptr;
  startBasis(warmBasis);

  bool bland = false;
  int degenerateRun = 0;
  const int maxIterations = kMaxIterationsPerRow * total;
  for (int iteration = 0;; ++iteration) {
    VOXROAD_ASSERT(iteration < maxIterations, "dense LP did not terminate (cycling)");
    loadBasis(basis);
    if (checkWarmStart && std::abs(B.determinant()) <= kPivotTolerance) {
      checkWarmStart = false;
      startBasis(nullptr);
      continue;
    }
    const Mat Binv = B.inverse();
    const Vec x = Binv * bB;
    const Vec lambda = Binv.transpose() * c;
    if (checkWarmStart) {
      checkWarmStart = false;
      if (lambda.minCoeff() < -dualTol) {
        startBasis(nullptr);
        continue;
      }
    }
    const double tol = kFeasibilityRel * dataScale + kRoundoffRel * x.cwiseAbs().maxCoeff();

    // Entering row: the most violated one, or under Bland's rule the violated one of lowest
    // index (real rows come first, so artificial rows need a look only if none is violated).
    int enter = -1;
    double worst = tol;
    for (int i = 0; i < n; ++i) {
      const double v = Eigen::Map<const Vec>(a + static_cast<std::ptrdiff_t>(D) * i).dot(x) - b[i];
      if (v > worst && !inBasis[i] && skipped[i] != kSkipped) {
        enter = i;
        if (bland) break;
        worst = v;
      }
    }
    if (!(bland && enter >= 0)) {
      for (int art = 0; art < 2 * D; ++art) {
        const double v = ((art % 2 == 0) ? x[art / 2] : -x[art / 2]) - bigM;
        if (v > worst && !inBasis[n + art]) {
          enter = n + art;
          if (bland) break;
          worst = v;
        }
      }
    }

    if (enter < 0) {
      bool restored = false;
      for (int i = 0; i < n; ++i) {
        if (skipped[i] != kSkipped) continue;
        const double v =
            Eigen::Map<const Vec>(a + static_cast<std::ptrdiff_t>(D) * i).dot(x) - b[i];
        if (v > kDuplicateRel * dataScale + tol) {
          skipped[i] = kNeverSkip;
          restored = true;
        }
      }
      if (restored) continue;
      Result result;
      result.status = Status::kOptimal;
      result.x.template head<D>() = x;
      result.value = c.dot(x);
      for (int k = 0; k < D; ++k) {
        // A binding artificial bound means the true optimum lies beyond M.
        if (basis[k] >= n && lambda[k] > dualTol) result.status = Status::kUnbounded;
      }
      return result;
    }

    // Ratio test: the entering row's multiplier grows by t while lambda - t * mu stays >= 0.
    Vec entering;
    const double enterRhs = loadRow(enter, entering);
    if (enter < n && skipped[enter] == 0 &&
        entering.dot(x) - enterRhs <= kDuplicateRel * dataScale + tol) {
      bool duplicate = false;
      for (int k = 0; k < D && !duplicate; ++k)
        duplicate = basis[k] < n && B.row(k).dot(entering) >= 1.0 - kParallelRel;
      if (duplicate) {
        skipped[enter] = kSkipped;
        continue;
      }
    }
    const Vec mu = Binv.transpose() * entering;
    int leave = -1;
    double bestStep = 0.0;
    for (int k = 0; k < D; ++k) {
      if (mu[k] <= kPivotTolerance) continue;
      const double step = lambda[k] <= dualTol ? 0.0 : lambda[k] / mu[k];
      bool take = leave < 0 || step < bestStep - dualTol;
      if (!take && step <= bestStep + dualTol) {
        // Tie: Bland takes the lowest row index; otherwise the largest pivot is the stablest.
        take = bland ? basis[k] < basis[leave] : mu[k] > mu[leave];
      }
      if (take) {
        leave = k;
        bestStep = step;
      }
    }
    if (leave < 0) {
      // No active row can give way: the dual is unbounded, so the entering row contradicts a
      // nonnegative combination of the active ones and no x satisfies all rows.
      return Result{};
    }
    degenerateRun = bestStep <= dualTol ? degenerateRun + 1 : 0;
    if (degenerateRun > kDegeneratePivotsPerDim * D) bland = true;
    inBasis[basis[leave]] = 0;
    inBasis[enter] = 1;
    basis[leave] = enter;
  }
}

}  // namespace voxroad::lp::detail
