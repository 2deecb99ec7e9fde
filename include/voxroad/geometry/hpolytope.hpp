/// @file
/// H-polytopes `{x : A x <= b}` in 3D world metres, with the small exact utilities that the
/// decomposition, the region graph and the planner need: redundancy removal, Chebyshev centre,
/// containment, vertex enumeration, intersection tests against boxes and other polytopes.
///
/// All tests that decide "has interior" use an explicit tolerance (see kGeometryTolerance);
/// rows are kept with unit-length normals.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace voxroad {

/// Default tolerance (metres) for "a point is inside a half-space" and "an intersection has
/// interior". Well below any voxel size voxroad handles (>= 1 mm) and well above the rounding
/// error of plane offsets computed from map coordinates of up to 1e4 m.
inline constexpr double kGeometryTolerance = 1e-9;

/// An axis-aligned box [lo, hi] in world metres.
struct AlignedBox {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
};

/// A point inside two convex sets and the radius of a ball around it inside both.
struct Witness {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double radius_m = 0.0;
};

/// Result of a Chebyshev-centre computation.
struct ChebyshevBall {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius_m = 0.0;  ///< Negative when the polytope is empty.
};

/// A polytope `A x <= b` with unit-length rows. Value type.
class HPolytope {
 public:
  using Matrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;

  HPolytope() = default;
  /// Builds from rows; each row of A is normalised (b scaled with it). Rows with a zero normal
  /// are rejected by an assertion (they are a bug of the caller).
  HPolytope(const Matrix& A, const Eigen::VectorXd& b);
  /// The polytope of an axis-aligned box (6 rows: +x, -x, +y, -y, +z, -z).
  static HPolytope fromBox(const AlignedBox& box);

  const Matrix& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }
  int rows() const { return static_cast<int>(b_.size()); }

  /// Appends the half-space n . x <= offset (n need not be unit; it is normalised).
  void addHalfspace(const Eigen::Vector3d& n, double offset);

  /// True if every row satisfies a_i . p <= b_i + tol.
  bool contains(const Eigen::Vector3d& p, double tol = kGeometryTolerance) const;

  /// Largest ball inside the polytope (a small LP). radius_m < 0 if the polytope is empty.
  /// Requires a bounded polytope (assertion).
  ChebyshevBall chebyshevCentre() const;

  /// Returns a copy without the rows that do not touch the polytope in a facet of positive area
  /// (each row tested with one small LP against all others). Duplicate rows keep the first one.
  HPolytope removeRedundant(double tol = kGeometryTolerance) const;

  /// Vertices of the (bounded) polytope, deduplicated to tol, in a deterministic order.
  std::vector<Eigen::Vector3d> vertices(double tol = 1e-9) const;

  /// Volume in m^3 of the (bounded) polytope.
  double volume() const;

  /// Exact test: does the polytope intersect the box with a positive-volume intersection,
  /// i.e. does the intersection contain a ball of radius > tol?
  bool intersectsBoxInterior(const AlignedBox& box, double tol = kGeometryTolerance) const;

  /// Exact test: the intersection of the two polytopes contains a ball of radius > tol. Returns
  /// the centre and radius of the largest such ball (the Chebyshev centre of the intersection).
  std::optional<Witness> intersects(const HPolytope& other, double tol = kGeometryTolerance) const;

 private:
  Matrix A_ = Matrix(0, 3);
  Eigen::VectorXd b_ = Eigen::VectorXd(0);
};

/// Small dense linear programs: maximise c . x subject to A x <= b, x in R^d, d <= 4.
/// Deterministic. Used by HPolytope; exposed for tests.
namespace lp {
enum class Status { kOptimal, kInfeasible, kUnbounded };
struct Result {
  Status status = Status::kInfeasible;
  Eigen::Vector4d x = Eigen::Vector4d::Zero();  ///< First d entries are the solution.
  double value = 0.0;
};
/// @param A row-major m x d (d = c.size(), 1 <= d <= 4); @param b size m.
Result maximise(const Eigen::Ref<const Eigen::MatrixXd>& A, const Eigen::Ref<const Eigen::VectorXd>& b,
                const Eigen::Ref<const Eigen::VectorXd>& c);
}  // namespace lp

}  // namespace voxroad
