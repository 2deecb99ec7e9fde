#include "voxroad/geometry/hpolytope.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "lp_kernel.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using lp::detail::SmallBuffer;

/// Polytopes up to this many rows run without heap allocation (intersections: twice that).
constexpr int kStackRows = 64;

/// Two unit normals closer than this (max-norm) are the same direction: a few ulps, i.e. the
/// same normal computed along different paths. Treating them as equal moves a plane by at most
/// 3e-14 * |x| in the local frame, far below any tolerance.
constexpr double kSameNormalTol = 1e-14;

/// The least-squares centre of the planes is used only if the Gram matrix sum(a a^T) has
/// det >= this * trace^3, i.e. the normals clearly span R^3 (otherwise the frame stays at 0).
constexpr double kMinGramDetRel = 1e-9;

/// removeRedundant bounds each LP with the cap a_i . x <= b_i + this + 2 tol. Any positive
/// value works; one metre keeps the LP well scaled for voxroad's region sizes.
constexpr double kRedundancyCap = 1.0;

/// The irredundancy witness steps this many tolerances outside the tested plane, so it
/// violates the plane by more than tol with margin for rounding.
constexpr double kWitnessStepTolerances = 2.0;

/// In the witness line search, rows with |a_j . d| below this count as parallel to the line
/// (their slack is then constant along it).
constexpr double kParallelSlope = 1e-12;

/// The start square of a facet polygon has this times the half-diagonal of the bounding box as
/// half side, so it covers the whole section of the box by the facet plane.
constexpr double kClipSquareMargin = 1.5;

/// Vertices closer than max(tol, this * box size) are merged: the floor covers the rounding of
/// the clipping when the caller passes tol = 0.
constexpr double kMergeRel = 1e-12;

/// Rows of one polytope (or of a box) as raw unit rows, row-major 3 per row.
struct RowBlock {
  const double* a = nullptr;
  const double* b = nullptr;
  int n = 0;
};

const double* rowPtr(const double* a, int i) { return a + static_cast<std::ptrdiff_t>(3) * i; }
Eigen::Map<const Vec3> rowOf(const double* a, int i) { return Eigen::Map<const Vec3>(rowPtr(a, i)); }

/// Direction code of an exactly axis-aligned unit row: 2k for +e_k, 2k + 1 for -e_k, else -1.
int axisCode(const double* a) {
  for (int k = 0; k < 3; ++k) {
    if (a[(k + 1) % 3] != 0.0 || a[(k + 2) % 3] != 0.0) continue;
    if (a[k] == 1.0) return 2 * k;
    if (a[k] == -1.0) return 2 * k + 1;
  }
  return -1;
}

/// The tightest axis-aligned row per direction code (an index into the concatenated rows).
struct AxisRows {
  std::array<int, 6> row{-1, -1, -1, -1, -1, -1};
  std::array<double, 6> offset{};

  void consider(int code, int index, double b) {
    if (code < 0) return;
    if (row[code] < 0 || b < offset[code]) {
      row[code] = index;
      offset[code] = b;
    }
  }
  bool complete() const {
    return std::all_of(row.begin(), row.end(), [](int r) { return r >= 0; });
  }
  double hi(int k) const { return offset[2 * k]; }
  double lo(int k) const { return -offset[2 * k + 1]; }
  Vec3 hiVec() const { return {hi(0), hi(1), hi(2)}; }
  Vec3 loVec() const { return {lo(0), lo(1), lo(2)}; }
};

AxisRows axisRows(const RowBlock* blocks, int count) {
  AxisRows axes;
  int base = 0;
  for (int blk = 0; blk < count; ++blk) {
    for (int i = 0; i < blocks[blk].n; ++i) {
      axes.consider(axisCode(rowPtr(blocks[blk].a, i)), base + i, blocks[blk].b[i]);
    }
    base += blocks[blk].n;
  }
  return axes;
}

/// Origin of the local frame the LPs run in: the centre of the axis rows if they bound a box,
/// else the least-squares point of the planes, else the world origin.
Vec3 frameOrigin(const RowBlock* blocks, int count, const AxisRows& axes) {
  if (axes.complete()) return 0.5 * (axes.loVec() + axes.hiVec());
  Eigen::Matrix3d gram = Eigen::Matrix3d::Zero();
  Vec3 moment = Vec3::Zero();
  for (int blk = 0; blk < count; ++blk) {
    for (int i = 0; i < blocks[blk].n; ++i) {
      const auto a = rowOf(blocks[blk].a, i);
      gram += a * a.transpose();
      moment += blocks[blk].b[i] * a;
    }
  }
  const double trace = gram.trace();
  if (gram.determinant() < kMinGramDetRel * trace * trace * trace) return Vec3::Zero();
  return gram.inverse() * moment;
}

/// Largest ball in the intersection of the blocks: the LP max r s.t. a_i . x + r <= b_i.
struct Ball {
  lp::Status status = lp::Status::kInfeasible;
  Vec3 centre = Vec3::Zero();
  double radius = 0.0;
};

Ball largestBall(const RowBlock* blocks, int count, const AxisRows& axes, const Vec3& origin) {
  int n = 0;
  for (int blk = 0; blk < count; ++blk) n += blocks[blk].n;
  SmallBuffer<double, 2 * kStackRows * 4> rows(4 * n);
  SmallBuffer<double, 2 * kStackRows> rhs(n);
  int index = 0;
  for (int blk = 0; blk < count; ++blk) {
    for (int i = 0; i < blocks[blk].n; ++i, ++index) {
      const auto a = rowOf(blocks[blk].a, i);
      double* out = rows.data() + 4 * index;
      out[0] = a[0];
      out[1] = a[1];
      out[2] = a[2];
      out[3] = 1.0;
      rhs[index] = blocks[blk].b[i] - a.dot(origin);
    }
  }
  // Warm start from the axis rows: the two faces of the thinnest axis carry multiplier 1/2
  // each (c = e_r is their average), two further faces complete a regular basis. The start
  // point is then the largest ball of the box, and only the other rows remain to enter.
  int warm[4];
  const int* warmBasis = nullptr;
  if (axes.complete()) {
    int thin = 0;
    for (int k = 1; k < 3; ++k) {
      if (axes.hi(k) - axes.lo(k) < axes.hi(thin) - axes.lo(thin)) thin = k;
    }
    warm[0] = axes.row[2 * thin];
    warm[1] = axes.row[2 * thin + 1];
    warm[2] = axes.row[2 * ((thin + 1) % 3)];
    warm[3] = axes.row[2 * ((thin + 2) % 3)];
    warmBasis = warm;
  }
  const lp::Result result = lp::detail::solve<4>(rows.data(), rhs.data(), n,
                                                 Eigen::Vector4d(0.0, 0.0, 0.0, 1.0), warmBasis);
  Ball ball;
  ball.status = result.status;
  if (result.status != lp::Status::kInfeasible) {
    ball.centre = origin + result.x.head<3>();
    ball.radius = result.x[3];
  }
  return ball;
}

/// Bounds [lo, hi] (local frame) of a polytope with local offsets bLocal. False if empty.
bool localBounds(const double* a, const double* bLocal, int m, const AxisRows& axes, Vec3& lo,
                 Vec3& hi) {
  if (axes.complete()) {
    for (int k = 0; k < 3; ++k) {
      hi[k] = bLocal[axes.row[2 * k]];
      lo[k] = -bLocal[axes.row[2 * k + 1]];
    }
    return true;
  }
  for (int code = 0; code < 6; ++code) {
    Vec3 direction = Vec3::Zero();
    direction[code / 2] = (code % 2 == 0) ? 1.0 : -1.0;
    const lp::Result r = lp::detail::solve<3>(a, bLocal, m, direction);
    if (r.status == lp::Status::kInfeasible) return false;
    VOXROAD_ASSERT(r.status == lp::Status::kOptimal, "HPolytope: polytope is unbounded");
    if (code % 2 == 0) {
      hi[code / 2] = r.value;
    } else {
      lo[code / 2] = -r.value;
    }
  }
  return true;
}

/// Clips a convex polygon (in 3D, on some plane) by n . x <= offset, Sutherland-Hodgman style.
/// Points within tol of the line count as on it and are kept, so no near-duplicate points are
/// created where the line passes through a vertex.
void clipPolygon(std::vector<Vec3>& polygon, std::vector<Vec3>& scratch,
                 std::vector<double>& distance, const Eigen::Map<const Vec3>& n, double offset,
                 double tol) {
  const int count = static_cast<int>(polygon.size());
  distance.resize(polygon.size());
  bool allInside = true;
  for (int k = 0; k < count; ++k) {
    distance[k] = n.dot(polygon[k]) - offset;
    allInside = allInside && distance[k] <= tol;
  }
  if (allInside) return;
  scratch.clear();
  for (int k = 0; k < count; ++k) {
    const int next = (k + 1 == count) ? 0 : k + 1;
    const double dP = distance[k];
    const double dQ = distance[next];
    const bool inP = dP <= tol;
    const bool inQ = dQ <= tol;
    if (inP) scratch.push_back(polygon[k]);
    // A crossing needs a new point only if the inside end is strictly inside.
    if (inP != inQ && std::min(dP, dQ) < -tol) {
      const double t = dP / (dP - dQ);
      scratch.push_back(polygon[k] + t * (polygon[next] - polygon[k]));
    }
  }
  polygon.swap(scratch);
}

/// Facet polygons of a bounded polytope in the local frame, each counter-clockwise seen from
/// outside. Of coplanar duplicate rows only the first gets a facet.
struct Facets {
  std::vector<Vec3> points;  ///< Polygon vertices, facet after facet.
  std::vector<int> start;    ///< Facet f spans points[start[f], start[f + 1]).
  std::vector<int> row;      ///< Row of facet f.
  int count() const { return static_cast<int>(row.size()); }
};

Facets facetPolygons(const double* a, const double* bLocal, int m, const Vec3& lo, const Vec3& hi,
                     double tol) {
  Facets facets;
  facets.start.push_back(0);
  const Vec3 centre = 0.5 * (lo + hi);
  const double halfSide = kClipSquareMargin * 0.5 * (hi - lo).norm() + tol;
  std::vector<Vec3> polygon;
  std::vector<Vec3> scratch;
  std::vector<double> distance;
  for (int i = 0; i < m; ++i) {
    const auto ai = rowOf(a, i);
    bool duplicate = false;
    for (int j = 0; j < i && !duplicate; ++j) {
      duplicate = (rowOf(a, j) - ai).cwiseAbs().maxCoeff() <= kSameNormalTol &&
                  std::abs(bLocal[j] - bLocal[i]) <= tol;
    }
    if (duplicate) continue;

    // Start square on the plane, centred at the projection of the box centre; (u, v, a_i) is a
    // right-handed frame, so the square runs counter-clockwise seen from outside.
    int least = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(ai[k]) < std::abs(ai[least])) least = k;
    }
    const Vec3 u = ai.cross(Vec3::Unit(least)).normalized();
    const Vec3 v = ai.cross(u);
    const Vec3 q = centre - (ai.dot(centre) - bLocal[i]) * ai;
    polygon.assign({q - halfSide * (u + v), q + halfSide * (u - v), q + halfSide * (u + v),
                    q - halfSide * (u - v)});
    for (int j = 0; j < m && !polygon.empty(); ++j) {
      if (j != i) clipPolygon(polygon, scratch, distance, rowOf(a, j), bLocal[j], tol);
    }
    if (polygon.empty()) continue;
    facets.points.insert(facets.points.end(), polygon.begin(), polygon.end());
    facets.start.push_back(static_cast<int>(facets.points.size()));
    facets.row.push_back(i);
  }
  return facets;
}

/// Rows of the polytope shifted into the frame at its own origin.
struct LocalFrame {
  Vec3 origin = Vec3::Zero();
  AxisRows axes;
};

LocalFrame localFrame(const HPolytope::Matrix& A, const Eigen::VectorXd& b) {
  const RowBlock block{A.data(), b.data(), static_cast<int>(b.size())};
  LocalFrame frame;
  frame.axes = axisRows(&block, 1);
  frame.origin = frameOrigin(&block, 1, frame.axes);
  return frame;
}

/// One removeRedundant pass. Rows live in the local frame, also as structure-of-arrays with
/// the offset of dropped rows (and of the row under test) set to +inf, so the O(m) witness
/// checks are branch-light loops. Rows sharing a normal are linked in circular lists, and the
/// tightest alive axis rows are tracked, so that most rows are settled by O(m) checks and only
/// the rest by an LP.
class RedundancyPass {
 public:
  RedundancyPass(const HPolytope::Matrix& A, const Eigen::VectorXd& b, double tol)
      : a_(A.data()),
        m_(static_cast<int>(b.size())),
        tol_(tol),
        local_(m_),
        nx_(m_),
        ny_(m_),
        nz_(m_),
        offset_(m_),
        code_(m_),
        sameNext_(m_),
        alive_(m_),
        lpRows_(3 * (m_ + 1)),
        lpRhs_(m_ + 1) {
    const LocalFrame frame = localFrame(A, b);
    axes_ = frame.axes;
    SmallBuffer<int, kStackRows> representatives(m_);
    int groups = 0;
    std::array<int, 6> axisGroup{-1, -1, -1, -1, -1, -1};
    for (int i = 0; i < m_; ++i) {
      const auto ai = rowOf(a_, i);
      local_[i] = b[i] - ai.dot(frame.origin);
      nx_[i] = ai[0];
      ny_[i] = ai[1];
      nz_[i] = ai[2];
      offset_[i] = local_[i];
      code_[i] = axisCode(rowPtr(a_, i));
      alive_[i] = 1;
      // Circular list of the rows sharing a normal (axis rows: sharing a direction code).
      int rep = code_[i] >= 0 ? axisGroup[code_[i]] : -1;
      for (int g = 0; g < groups && rep < 0 && code_[i] < 0; ++g) {
        const int r = representatives[g];
        if (code_[r] < 0 && (rowOf(a_, r) - ai).cwiseAbs().maxCoeff() <= kSameNormalTol) rep = r;
      }
      if (rep < 0) {
        sameNext_[i] = i;
        representatives[groups++] = i;
        if (code_[i] >= 0) axisGroup[code_[i]] = i;
      } else {
        sameNext_[i] = sameNext_[rep];
        sameNext_[rep] = i;
      }
    }
    for (int code = 0; code < 6; ++code) {
      if (axes_.row[code] >= 0) axes_.offset[code] = local_[axes_.row[code]];
    }
  }

  /// Tests the rows from the last to the first, dropping the redundant ones as it goes.
  void run() {
    kept_ = m_;
    for (int i = m_ - 1; i >= 0; --i) {
      offset_[i] = kInfinity;  // row i is not among "the others" while it is tested
      if (!redundant(i)) {
        offset_[i] = local_[i];
        continue;
      }
      alive_[i] = 0;
      --kept_;
      const int code = code_[i];
      if (code >= 0 && axes_.row[code] == i) {
        // The tightest axis row of this direction went: the next tightest alive one takes over.
        axes_.row[code] = -1;
        for (int j = sameNext_[i]; j != i; j = sameNext_[j]) {
          if (alive_[j]) axes_.consider(code, j, local_[j]);
        }
      }
    }
  }

  bool alive(int i) const { return alive_[i] != 0; }
  int kept() const { return kept_; }

 private:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  bool redundant(int i) {
    const auto ai = rowOf(a_, i);
    const double bi = local_[i];
    // 1. An alive row with the same normal and an offset at most bi + tol implies row i. (A
    //    later survivor is tighter by more than tol; an earlier one wins ties: keep the first.)
    for (int j = sameNext_[i]; j != i; j = sameNext_[j]) {
      if (alive_[j] && local_[j] <= bi + tol_) return true;
    }
    // 2. Certificate: the maximum of a_i . x over the box of the alive axis rows. (For an axis
    //    row that is check 1.) The maximiser, taken mid-edge for a zero component of a_i, is
    //    the box point deepest beyond the plane.
    const bool box = axes_.complete();
    const Vec3 centre = box ? Vec3(0.5 * (axes_.loVec() + axes_.hiVec())) : Vec3::Zero();
    Vec3 deepest = centre;
    if (box && code_[i] < 0) {
      for (int k = 0; k < 3; ++k) {
        if (ai[k] != 0.0) deepest[k] = ai[k] > 0.0 ? axes_.hi(k) : axes_.lo(k);
      }
      if (ai.dot(deepest) <= bi + tol_) return true;
    }
    // 3. Witness search just outside the plane, on the plane a_i . x = bi + 2 tol: any point
    //    there satisfying every other alive row proves the maximum exceeds bi + tol. The
    //    search runs along two lines in the plane through a base point: the point on the
    //    segment from the deepest box point towards the box centre (for a chamfer: the middle
    //    of its facet), or the foot of the perpendicular from the box centre (a face centre).
    const double target = bi + kWitnessStepTolerances * tol_;
    Vec3 base = centre + (target - ai.dot(centre)) * ai;
    const double drop = ai.dot(deepest - centre);
    if (code_[i] < 0 && drop > 0.0) {
      base = deepest + ((ai.dot(deepest) - target) / drop) * (centre - deepest);
    }
    // Line directions: across and along the box edge a chamfer cuts (the axis a_i lacks), or
    // the two other axes for a box face; any orthonormal pair in the plane otherwise.
    int least = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(ai[k]) < std::abs(ai[least])) least = k;
    }
    const Vec3 along = ai[least] == 0.0 ? Vec3(Vec3::Unit(least))
                                        : Vec3(ai.cross(Vec3::Unit(least)).normalized());
    const Vec3 across = ai.cross(along).normalized();
    if (ai.dot(base) - bi > tol_ &&
        (lineWitness(base, across) || lineWitness(base, along))) {
      return false;
    }
    return !lpIrredundant(i);
  }

  /// Searches the line base + t d for a point satisfying every other alive row: the interval
  /// of admissible t from one pass, then its midpoint verified exactly.
  bool lineWitness(const Vec3& base, const Vec3& d) const {
    double tMin = -kInfinity;
    double tMax = kInfinity;
    for (int j = 0; j < m_; ++j) {
      const double slope = nx_[j] * d[0] + ny_[j] * d[1] + nz_[j] * d[2];
      const double slack = offset_[j] - (nx_[j] * base[0] + ny_[j] * base[1] + nz_[j] * base[2]);
      if (slope > kParallelSlope) {
        tMax = std::min(tMax, slack / slope);
      } else if (slope < -kParallelSlope) {
        tMin = std::max(tMin, slack / slope);
      } else if (slack < 0.0) {
        return false;
      }
    }
    if (!(tMin < tMax)) return false;
    double t = 0.0;
    if (std::isfinite(tMin) && std::isfinite(tMax)) {
      t = 0.5 * (tMin + tMax);
    } else if (std::isfinite(tMin)) {
      t = std::max(0.0, tMin + 1.0);
    } else if (std::isfinite(tMax)) {
      t = std::min(0.0, tMax - 1.0);
    }
    const Vec3 y = base + t * d;
    int violated = 0;
    for (int j = 0; j < m_; ++j) {
      violated += (nx_[j] * y[0] + ny_[j] * y[1] + nz_[j] * y[2] > offset_[j]) ? 1 : 0;
    }
    return violated == 0;
  }

  /// 4. The LP max a_i . x over the other alive rows and the cap; true if it exceeds bi + tol.
  bool lpIrredundant(int i) {
    const auto ai = rowOf(a_, i);
    const double bi = local_[i];
    int n = 0;
    std::array<int, 6> compact{};
    for (int j = 0; j < m_; ++j) {
      if (j == i || !alive_[j]) continue;
      if (code_[j] >= 0 && axes_.row[code_[j]] == j) compact[code_[j]] = n;
      std::copy(rowPtr(a_, j), rowPtr(a_, j) + 3, lpRows_.data() + 3 * n);
      lpRhs_[n++] = local_[j];
    }
    std::copy(ai.data(), ai.data() + 3, lpRows_.data() + 3 * n);
    lpRhs_[n] = bi + kRedundancyCap + 2.0 * tol_;
    const int cap = n++;
    // Warm start: the cap carries multiplier 1 (c = a_i); two box faces across the smallest
    // components of a_i (multiplier 0) make the basis regular. These faces are never row i.
    int warm[3];
    const int* warmBasis = nullptr;
    int largest = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(ai[k]) > std::abs(ai[largest])) largest = k;
    }
    const int k1 = (largest + 1) % 3;
    const int k2 = (largest + 2) % 3;
    const int c1 = 2 * k1 + (ai[k1] >= 0.0 ? 0 : 1);
    const int c2 = 2 * k2 + (ai[k2] >= 0.0 ? 0 : 1);
    if (axes_.row[c1] >= 0 && axes_.row[c1] != i && axes_.row[c2] >= 0 && axes_.row[c2] != i) {
      warm[0] = cap;
      warm[1] = compact[c1];
      warm[2] = compact[c2];
      warmBasis = warm;
    }
    const lp::Result r = lp::detail::solve<3>(lpRows_.data(), lpRhs_.data(), n, Vec3(ai), warmBasis);
    // Infeasible others: the polytope is empty, and keeping the row keeps it empty.
    return !(r.status == lp::Status::kOptimal && r.value <= bi + tol_);
  }

  const double* a_;
  int m_;
  double tol_;
  int kept_ = 0;
  SmallBuffer<double, kStackRows> local_;
  SmallBuffer<double, kStackRows> nx_;
  SmallBuffer<double, kStackRows> ny_;
  SmallBuffer<double, kStackRows> nz_;
  SmallBuffer<double, kStackRows> offset_;  ///< local_ for alive rows, +inf otherwise
  SmallBuffer<int, kStackRows> code_;
  SmallBuffer<int, kStackRows> sameNext_;
  SmallBuffer<char, kStackRows> alive_;
  SmallBuffer<double, 3 * (kStackRows + 1)> lpRows_;
  SmallBuffer<double, kStackRows + 1> lpRhs_;
  AxisRows axes_;
};

}  // namespace

HPolytope::HPolytope(const Matrix& A, const Eigen::VectorXd& b) : A_(A), b_(b) {
  VOXROAD_ASSERT(A.rows() == b.size(), detail::concat("HPolytope: A has ", A.rows(),
                                                      " rows but b has ", b.size(), " entries"));
  for (int i = 0; i < rows(); ++i) {
    const double norm = A_.row(i).norm();
    VOXROAD_ASSERT(std::isfinite(norm) && norm > 0.0,
                   detail::concat("HPolytope: row ", i, " has a zero or non-finite normal"));
    A_.row(i) /= norm;
    b_[i] /= norm;
  }
}

HPolytope HPolytope::fromBox(const AlignedBox& box) {
  HPolytope p;
  p.A_.resize(6, 3);
  p.b_.resize(6);
  p.A_.setZero();
  for (int k = 0; k < 3; ++k) {
    p.A_(2 * k, k) = 1.0;
    p.A_(2 * k + 1, k) = -1.0;
    p.b_[2 * k] = box.hi[k];
    p.b_[2 * k + 1] = -box.lo[k];
  }
  return p;
}

void HPolytope::addHalfspace(const Eigen::Vector3d& n, double offset) {
  const double norm = n.norm();
  VOXROAD_ASSERT(std::isfinite(norm) && norm > 0.0,
                 "HPolytope::addHalfspace: zero or non-finite normal");
  const int m = rows();
  A_.conservativeResize(m + 1, Eigen::NoChange);
  b_.conservativeResize(m + 1);
  A_.row(m) = n.transpose() / norm;
  b_[m] = offset / norm;
}

bool HPolytope::contains(const Eigen::Vector3d& p, double tol) const {
  for (int i = 0; i < rows(); ++i) {
    if (rowOf(A_.data(), i).dot(p) > b_[i] + tol) return false;
  }
  return true;
}

ChebyshevBall HPolytope::chebyshevCentre() const {
  const RowBlock block{A_.data(), b_.data(), rows()};
  const LocalFrame frame = localFrame(A_, b_);
  const Ball ball = largestBall(&block, 1, frame.axes, frame.origin);
  VOXROAD_ASSERT(ball.status == lp::Status::kOptimal,
                 "HPolytope::chebyshevCentre: the polytope contains arbitrarily large balls");
  return ChebyshevBall{ball.centre, ball.radius};
}

HPolytope HPolytope::removeRedundant(double tol) const {
  RedundancyPass pass(A_, b_, tol);
  pass.run();
  HPolytope out;
  out.A_.resize(pass.kept(), 3);
  out.b_.resize(pass.kept());
  int row = 0;
  for (int i = 0; i < rows(); ++i) {
    if (!pass.alive(i)) continue;
    out.A_.row(row) = A_.row(i);
    out.b_[row] = b_[i];
    ++row;
  }
  return out;
}

std::vector<Eigen::Vector3d> HPolytope::vertices(double tol) const {
  const int m = rows();
  const LocalFrame frame = localFrame(A_, b_);
  std::vector<double> local(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) local[i] = b_[i] - rowOf(A_.data(), i).dot(frame.origin);
  Vec3 lo;
  Vec3 hi;
  if (!localBounds(A_.data(), local.data(), m, frame.axes, lo, hi)) return {};
  const Facets facets = facetPolygons(A_.data(), local.data(), m, lo, hi, tol);

  std::vector<Vec3> candidates = facets.points;
  std::sort(candidates.begin(), candidates.end(), [](const Vec3& p, const Vec3& q) {
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
  });
  const double mergeTol = std::max(tol, kMergeRel * std::max(1.0, (hi - lo).norm()));
  std::vector<Vec3> result;
  for (const Vec3& p : candidates) {
    // Sorted by x, so only accepted points within mergeTol in x can be duplicates.
    bool duplicate = false;
    for (auto it = result.rbegin(); it != result.rend() && p.x() - it->x() <= mergeTol; ++it) {
      if ((p - *it).norm() <= mergeTol) {
        duplicate = true;
        break;
      }
    }
    if (!duplicate) result.push_back(p);
  }
  for (Vec3& p : result) p += frame.origin;
  return result;
}

double HPolytope::volume() const {
  const int m = rows();
  const LocalFrame frame = localFrame(A_, b_);
  std::vector<double> local(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i) local[i] = b_[i] - rowOf(A_.data(), i).dot(frame.origin);
  Vec3 lo;
  Vec3 hi;
  if (!localBounds(A_.data(), local.data(), m, frame.axes, lo, hi)) return 0.0;
  const Facets facets =
      facetPolygons(A_.data(), local.data(), m, lo, hi, kGeometryTolerance);
  // Divergence theorem: sum over facets of (distance of the plane from the frame origin) times
  // (facet area) / 3.
  double volume = 0.0;
  for (int f = 0; f < facets.count(); ++f) {
    const int i = facets.row[f];
    const Vec3& p0 = facets.points[facets.start[f]];
    Vec3 areaVector = Vec3::Zero();
    for (int k = facets.start[f] + 1; k + 1 < facets.start[f + 1]; ++k) {
      areaVector += (facets.points[k] - p0).cross(facets.points[k + 1] - p0);
    }
    volume += local[i] * 0.5 * rowOf(A_.data(), i).dot(areaVector) / 3.0;
  }
  return std::max(volume, 0.0);
}

bool HPolytope::intersectsBoxInterior(const AlignedBox& box, double tol) const {
  std::array<double, 18> boxRows{};
  std::array<double, 6> boxRhs{};
  for (int k = 0; k < 3; ++k) {
    boxRows[3 * (2 * k) + k] = 1.0;
    boxRows[3 * (2 * k + 1) + k] = -1.0;
    boxRhs[2 * k] = box.hi[k];
    boxRhs[2 * k + 1] = -box.lo[k];
  }
  const RowBlock blocks[2] = {{boxRows.data(), boxRhs.data(), 6}, {A_.data(), b_.data(), rows()}};
  const AxisRows axes = axisRows(blocks, 2);

  // The intersection lies in the box cut by the polytope's axis rows: too thin means no ball.
  const Vec3 lo = axes.loVec();
  const Vec3 hi = axes.hiVec();
  const double halfThickness = 0.5 * (hi - lo).minCoeff();
  if (halfThickness <= tol) return false;

  // Cheap accept: the largest ball of that box, shrunk by the other rows, is inside both.
  const Vec3 centre = 0.5 * (lo + hi);
  double radius = halfThickness;
  for (int i = 0; i < rows() && radius > tol; ++i) {
    if (axisCode(rowPtr(A_.data(), i)) < 0) {
      radius = std::min(radius, b_[i] - rowOf(A_.data(), i).dot(centre));
    }
  }
  if (radius > tol) return true;

  const Ball ball = largestBall(blocks, 2, axes, centre);
  return ball.status != lp::Status::kInfeasible && ball.radius > tol;
}

std::optional<Witness> HPolytope::intersects(const HPolytope& other, double tol) const {
  const RowBlock blocks[2] = {{A_.data(), b_.data(), rows()},
                              {other.A_.data(), other.b_.data(), other.rows()}};
  const AxisRows axes = axisRows(blocks, 2);
  if (axes.complete() && 0.5 * (axes.hiVec() - axes.loVec()).minCoeff() <= tol) {
    return std::nullopt;
  }
  const Vec3 origin = frameOrigin(blocks, 2, axes);
  const Ball ball = largestBall(blocks, 2, axes, origin);
  if (ball.status == lp::Status::kInfeasible || ball.radius <= tol) return std::nullopt;
  return Witness{ball.centre, ball.radius};
}

}  // namespace voxroad
