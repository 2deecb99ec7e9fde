#include <algorithm>
#include <cmath>

#include "geometry/lp.hpp"
#include "geometry/lp_kernel.hpp"
#include "voxroad/error.hpp"
#include "voxroad/geometry/hpolytope.hpp"

namespace voxroad::lp {
namespace {

/// Problems up to this many rows are normalised into stack buffers.
constexpr int kStackRows = 64;

/// A row whose norm is below this fraction of the longest row's norm is a zero row: its
/// direction is rounding noise, so only the sign of its offset carries information.
constexpr double kZeroRowRel = 1e-12;

template <int D>
Result maximiseFixed(const Eigen::Ref<const Eigen::MatrixXd>& A,
                     const Eigen::Ref<const Eigen::VectorXd>& b,
                     const Eigen::Ref<const Eigen::VectorXd>& c) {
  const int m = static_cast<int>(A.rows());
  double maxNorm = 0.0;
  double maxOffset = 1.0;
  for (int i = 0; i < m; ++i) {
    maxNorm = std::max(maxNorm, A.row(i).norm());
    maxOffset = std::max(maxOffset, std::abs(b[i]));
  }

  detail::SmallBuffer<double, kStackRows * D> rows(m * D);
  detail::SmallBuffer<double, kStackRows> rhs(m);
  int n = 0;
  for (int i = 0; i < m; ++i) {
    const double norm = A.row(i).norm();
    if (norm <= kZeroRowRel * maxNorm) {
      // 0 . x <= b_i holds for every x or for none.
      if (b[i] < -detail::kFeasibilityRel * maxOffset) return Result{};
      continue;
    }
    for (int k = 0; k < D; ++k)
      rows[n * D + k] = A(i, k) / norm;
    rhs[n] = b[i] / norm;
    ++n;
  }
  const Eigen::Matrix<double, D, 1> objective = c;
  return detail::solve<D>(rows.data(), rhs.data(), n, objective);
}

}  // namespace

Result maximise(const Eigen::Ref<const Eigen::MatrixXd>& A,
                const Eigen::Ref<const Eigen::VectorXd>& b,
                const Eigen::Ref<const Eigen::VectorXd>& c) {
  const auto d = c.size();
  VOXROAD_ASSERT(d >= 1 && d <= 4,
                 ::voxroad::detail::concat("lp::maximise supports 1..4 variables, got ", d));
  VOXROAD_ASSERT(A.cols() == d, ::voxroad::detail::concat("lp::maximise: A has ", A.cols(),
                                                          " columns but c has ", d, " entries"));
  VOXROAD_ASSERT(A.rows() == b.size(),
                 ::voxroad::detail::concat("lp::maximise: A has ", A.rows(), " rows but b has ",
                                           b.size(), " entries"));
  switch (d) {
    case 1:
      return maximiseFixed<1>(A, b, c);
    case 2:
      return maximiseFixed<2>(A, b, c);
    case 3:
      return maximiseFixed<3>(A, b, c);
    default:
      return maximiseFixed<4>(A, b, c);
  }
}

}  // namespace voxroad::lp
