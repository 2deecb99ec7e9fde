/// @file
/// H-polytopes `{x : A x <= b}` in 3D world metres, with the small exact utilities that the
/// decomposition, the region graph and the planner need: redundancy removal, Chebyshev centre,
/// containment, vertex enumeration, intersection tests against boxes and other polytopes.
///
/// All tests that decide "has interior" use an explicit tolerance (see kGeometryTolerance);
/// rows are kept with unit-length normals.
///
/// Internally every LP is solved in a local frame centred on the polytope (the centre of its
/// axis-aligned rows, or a least-squares centre of its planes), so results stay accurate to well
/// below kGeometryTolerance for map coordinates of up to 1e4 m. The hot-path queries
/// (contains, chebyshevCentre, removeRedundant, intersectsBoxInterior, intersects) do not
/// allocate for polytopes of up to 64 rows (128 for intersects), apart from the returned value.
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
  /// Builds from rows; each row of A is normalised (b scaled with it). Rows with a zero (or
  /// non-finite) normal are rejected by an assertion (they are a bug of the caller), as is a
  /// size mismatch between A and b.
  HPolytope(const Matrix& A, const Eigen::VectorXd& b);
  /// The polytope of an axis-aligned box (6 rows: +x, -x, +y, -y, +z, -z). An inverted box
  /// (lo > hi on some axis) gives an empty polytope.
  static HPolytope fromBox(const AlignedBox& box);
  /// Rows that are unit already (as stored by a roadmap file), kept bit for bit: no
  /// normalisation. Asserts that every normal's length is within 1e-9 of 1.
  static HPolytope fromUnitRows(const Matrix& A, const Eigen::VectorXd& b);

  const Matrix& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }
  int rows() const { return static_cast<int>(b_.size()); }

  /// Appends the half-space n . x <= offset (n need not be unit; it is normalised). A zero
  /// normal is rejected by an assertion.
  void addHalfspace(const Eigen::Vector3d& n, double offset);

  /// True if every row satisfies a_i . p <= b_i + tol.
  bool contains(const Eigen::Vector3d& p, double tol = kGeometryTolerance) const;

  /// Largest ball inside the polytope (a small LP). radius_m < 0 if the polytope is empty; the
  /// centre then minimises the largest row violation. Requires a polytope whose inscribed
  /// radius is bounded (assertion); a bounded polytope always qualifies. For an unbounded
  /// polytope with a bounded radius (a slab, say) the centre may lie very far away.
  ChebyshevBall chebyshevCentre() const;

  /// Returns a copy without the rows that do not touch the polytope in a facet of positive area
  /// (each row tested with one small LP against all others). Duplicate rows keep the first one.
  ///
  /// Precisely: rows are tested from the last to the first; row i is dropped when
  /// `max a_i . x` subject to the rows not dropped so far (except i itself) and the cap
  /// `a_i . x <= b_i + 1 + 2 tol` (which keeps the LP bounded) is `<= b_i + tol`. So a row
  /// touching the polytope only in an edge or a vertex, or cutting off a sliver thinner than
  /// tol, is dropped; of two rows describing the same half-space (to tol) the earlier one
  /// stays. Row order is preserved. For an empty polytope the result is a subset of the rows
  /// that is still empty. Most rows are settled by O(m) sufficient conditions for the LP's
  /// verdict (a dominating parallel row, the box of the axis-aligned rows, a witness point found
  /// by a line search); only the rest need the LP itself.
  HPolytope removeRedundant(double tol = kGeometryTolerance) const;

  /// The rows whose `keep` entry is true (one entry per row), in order, copied bit for bit.
  HPolytope selectRows(const std::vector<bool>& keep) const;

  /// Vertices of the (bounded) polytope, deduplicated to tol (no two returned vertices are
  /// closer than tol), sorted lexicographically by (x, y, z). Empty for an empty polytope.
  /// Computed by clipping the bounding box (the axis-aligned rows, or 6 LPs) by every row as a
  /// polyhedron of polygon faces; points within tol of a plane count as on it, so planes
  /// through existing vertices or edges add no near-duplicates. Requires a bounded polytope
  /// (assertion).
  std::vector<Eigen::Vector3d> vertices(double tol = kGeometryTolerance) const;

  /// Volume in m^3 of the (bounded) polytope; 0 when it is empty. Requires a bounded polytope
  /// (assertion).
  double volume() const;

  /// Exact test: does the polytope intersect the box with a positive-volume intersection,
  /// i.e. does the intersection contain a ball of radius > tol? Boxes sharing only a face, an
  /// edge or a corner with the polytope do not intersect it.
  bool intersectsBoxInterior(const AlignedBox& box, double tol = kGeometryTolerance) const;

  /// Exact test: the intersection of the two polytopes contains a ball of radius > tol. Returns
  /// the centre and radius of the largest such ball (the Chebyshev centre of the intersection).
  /// If the intersection contains arbitrarily large balls, the returned ball is a very large
  /// one (radius >= 1e7 m) rather than infinity.
  std::optional<Witness> intersects(const HPolytope& other, double tol = kGeometryTolerance) const;

  /// Exact test for polytopes that meet without overlapping: a facet plane of this polytope is
  /// a facet plane of `other` with the opposite normal (normals opposite to 1e-9, offsets equal
  /// to kGeometryTolerance), and the two polytopes' closed sets meet in that plane in a patch
  /// holding a disc of radius > min_radius_m. Returns the centre of such a disc (on the plane,
  /// inside both polytopes to kGeometryTolerance) and its radius: in a plane normal to an axis,
  /// the disc at the centre of the patch's axis-aligned bounds when it is large enough (no LP;
  /// side by side boxes), else the largest disc (an LP; radius capped at 1e3 m). Polytopes that
  /// intersect with interior may also share such a plane; callers ask intersects() first.
  std::optional<Witness> touches(const HPolytope& other,
                                 double min_radius_m = kGeometryTolerance) const;

 private:
  Matrix A_ = Matrix(0, 3);
  Eigen::VectorXd b_ = Eigen::VectorXd(0);
};

/// True if every row is vertical (a_z = 0) or horizontal (a = (0, 0, a_z)): a prism standing on
/// the xy plane, as every region of a 2D map is and most regions of an extruded floor plan are
/// (the expansion makes such rows exactly, and a file stores them exactly).
bool isPrism(const HPolytope& polytope);

}  // namespace voxroad
