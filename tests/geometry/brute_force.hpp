// Brute-force references for the geometry tests: exhaustive vertex enumeration, independent of
// the dual simplex and of the facet clipping they check.
#pragma once

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "voxroad/geometry/hpolytope.hpp"

namespace voxroad::test {

/// Calls visit(indices) for every size-k subset of {0, ..., n-1} in lexicographic order.
inline void forEachSubset(int n, int k, const std::function<void(const std::vector<int>&)>& visit) {
  std::vector<int> idx(static_cast<std::size_t>(k));
  std::function<void(int, int)> rec = [&](int pos, int first) {
    if (pos == k) {
      visit(idx);
      return;
    }
    for (int i = first; i <= n - (k - pos); ++i) {
      idx[pos] = i;
      rec(pos + 1, i + 1);
    }
  };
  if (k <= n) rec(0, 0);
}

struct BruteLp {
  bool feasible = false;
  double value = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd x;
};

/// Best basic feasible solution of max c.x s.t. A x <= b: solves every d-row subset. Exact for
/// pointed feasible sets (A of full column rank) with a bounded objective.
inline BruteLp bruteForceLp(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                            const Eigen::VectorXd& c, double feasTol = 1e-9) {
  const int m = static_cast<int>(A.rows());
  const int d = static_cast<int>(A.cols());
  BruteLp best;
  forEachSubset(m, d, [&](const std::vector<int>& rows) {
    Eigen::MatrixXd B(d, d);
    Eigen::VectorXd rhs(d);
    for (int k = 0; k < d; ++k) {
      B.row(k) = A.row(rows[k]).normalized();
      rhs[k] = b[rows[k]] / A.row(rows[k]).norm();
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(B);
    if (std::abs(lu.determinant()) < 1e-10) return;
    const Eigen::VectorXd x = lu.solve(rhs);
    // Absolute tolerance plus the rounding of a . x far from the origin.
    const double tol = feasTol + 1e-14 * x.cwiseAbs().maxCoeff();
    for (int i = 0; i < m; ++i) {
      if (A.row(i).dot(x) - b[i] > tol * A.row(i).norm()) return;
    }
    const double value = c.dot(x);
    if (!best.feasible || value > best.value) {
      best.feasible = true;
      best.value = value;
      best.x = x;
    }
  });
  return best;
}

/// Vertices of a polytope from all row triples, deduplicated to dedupTol.
inline std::vector<Eigen::Vector3d> bruteForceVertices(const HPolytope& p, double feasTol = 1e-9,
                                                       double dedupTol = 1e-7) {
  std::vector<Eigen::Vector3d> out;
  forEachSubset(p.rows(), 3, [&](const std::vector<int>& r) {
    Eigen::Matrix3d B;
    Eigen::Vector3d rhs;
    for (int k = 0; k < 3; ++k) {
      B.row(k) = p.A().row(r[k]);
      rhs[k] = p.b()[r[k]];
    }
    Eigen::FullPivLU<Eigen::Matrix3d> lu(B);
    if (std::abs(lu.determinant()) < 1e-9) return;
    const Eigen::Vector3d v = lu.solve(rhs);
    if (!p.contains(v, feasTol + 1e-14 * v.cwiseAbs().maxCoeff())) return;
    for (const auto& w : out) {
      if ((w - v).norm() <= dedupTol) return;
    }
    out.push_back(v);
  });
  return out;
}

/// Rows carrying a facet of positive area: at least 3 non-collinear vertices lie on the plane.
/// Of coplanar duplicate rows only the first counts.
inline std::vector<int> facetRows(const HPolytope& p, const std::vector<Eigen::Vector3d>& verts,
                                  double onTol = 1e-7, double areaTol = 1e-9) {
  std::vector<int> rows;
  for (int i = 0; i < p.rows(); ++i) {
    bool duplicate = false;
    for (int j = 0; j < i; ++j) {
      duplicate = duplicate || ((p.A().row(j) - p.A().row(i)).norm() < 1e-9 &&
                                std::abs(p.b()[j] - p.b()[i]) < 1e-9);
    }
    if (duplicate) continue;
    std::vector<Eigen::Vector3d> on;
    for (const auto& v : verts) {
      if (std::abs(p.A().row(i).dot(v) - p.b()[i]) <= onTol) on.push_back(v);
    }
    double area = 0.0;
    for (std::size_t a = 0; a < on.size(); ++a) {
      for (std::size_t b = a + 1; b < on.size(); ++b) {
        for (std::size_t c = b + 1; c < on.size(); ++c) {
          area = std::max(area, (on[b] - on[a]).cross(on[c] - on[a]).norm());
        }
      }
    }
    if (area > areaTol) rows.push_back(i);
  }
  return rows;
}

/// Volume from a vertex list: every facet polygon (vertices on a facet row, ordered by angle)
/// contributes height * area / 3 relative to the vertex centroid.
inline double bruteForceVolume(const HPolytope& p, const std::vector<Eigen::Vector3d>& verts) {
  if (verts.empty()) return 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& v : verts)
    centroid += v;
  centroid /= static_cast<double>(verts.size());
  double volume = 0.0;
  for (int i : facetRows(p, verts)) {
    const Eigen::Vector3d n = p.A().row(i).transpose();
    std::vector<Eigen::Vector3d> on;
    for (const auto& v : verts) {
      if (std::abs(n.dot(v) - p.b()[i]) <= 1e-7) on.push_back(v);
    }
    Eigen::Vector3d mid = Eigen::Vector3d::Zero();
    for (const auto& v : on)
      mid += v;
    mid /= static_cast<double>(on.size());
    const Eigen::Vector3d u = (on[0] - mid).normalized();
    const Eigen::Vector3d w = n.cross(u);
    std::sort(on.begin(), on.end(), [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return std::atan2((a - mid).dot(w), (a - mid).dot(u)) <
             std::atan2((b - mid).dot(w), (b - mid).dot(u));
    });
    double area = 0.0;
    for (std::size_t k = 0; k < on.size(); ++k) {
      area += n.dot((on[k] - mid).cross(on[(k + 1) % on.size()] - mid)) / 2.0;
    }
    volume += (p.b()[i] - n.dot(centroid)) * area / 3.0;
  }
  return volume;
}

/// A box with random "chamfer" rows (s e_a + e_b) . x <= offset as the decomposition makes
/// them: each cuts the box edge (a, b) to a random depth, touches it exactly, or misses it.
inline HPolytope randomChamferedBox(std::mt19937& rng, const Eigen::Vector3d& offset,
                                    int chamfers) {
  std::uniform_real_distribution<double> extent(0.25, 3.0);
  std::uniform_int_distribution<int> axis(0, 2);
  std::uniform_int_distribution<int> coin(0, 1);
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_real_distribution<double> depthFraction(0.02, 0.7);
  const double slopes[] = {1.0, 0.5, 2.0};
  AlignedBox box;
  box.lo = offset;
  box.hi = offset + Eigen::Vector3d(extent(rng), extent(rng), extent(rng));
  HPolytope p = HPolytope::fromBox(box);
  for (int c = 0; c < chamfers; ++c) {
    const int a = axis(rng);
    const int b = (a + 1 + coin(rng)) % 3;
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[a] = slopes[std::uniform_int_distribution<int>(0, 2)(rng)] * (coin(rng) ? 1.0 : -1.0);
    n[b] = coin(rng) ? 1.0 : -1.0;
    double support = 0.0;  // max of n . x over the box
    for (int k = 0; k < 3; ++k)
      support += n[k] * (n[k] > 0 ? box.hi[k] : box.lo[k]);
    // The edge n points to: its two lengths along a and b bound the useful depth.
    const double span = std::min(std::abs(n[a]) * (box.hi[a] - box.lo[a]),
                                 std::abs(n[b]) * (box.hi[b] - box.lo[b]));
    const int k = kind(rng);
    double off = support - depthFraction(rng) * span;
    if (k == 0) off = support;               // exactly through the box edge
    if (k == 1) off = support + 0.3 * span;  // misses the box
    p.addHalfspace(n, off);
  }
  return p;
}

}  // namespace voxroad::test
