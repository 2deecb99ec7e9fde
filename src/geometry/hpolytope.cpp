#include "voxroad/geometry/hpolytope.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "geometry/lp_kernel.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using Vec3 = Eigen::Vector3d;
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

/// A witness must satisfy every other row with at least this slack times max(1, |b|_inf) (local
/// frame): far above the rounding of a . x there, so the point needs no exact re-check.
constexpr double kWitnessMarginRel = 1e-12;

/// Vertices closer than max(tol, this * box size) are merged: the floor covers the rounding of
/// the clipping when the caller passes tol = 0.
constexpr double kMergeRel = 1e-12;

/// Rows of one polytope (or of a box) as raw unit rows, row-major 3 per row.
struct RowBlock {
  const double* a = nullptr;
  const double* b = nullptr;
  int n = 0;
};

const double* rowPtr(const double* a, int i) {
  return a + static_cast<std::ptrdiff_t>(3) * i;
}
Eigen::Map<const Vec3> rowOf(const double* a, int i) {
  return Eigen::Map<const Vec3>(rowPtr(a, i));
}

/// Direction code of an exactly axis-aligned unit row: 2k for +e_k, 2k + 1 for -e_k, else -1.
int axisCode(const double* a) {
  const bool zero0 = a[0] == 0.0;
  const bool zero1 = a[1] == 0.0;
  const bool zero2 = a[2] == 0.0;
  int k = -1;
  if (zero1 && zero2) {
    k = 0;
  } else if (zero0 && zero2) {
    k = 1;
  } else if (zero0 && zero1) {
    k = 2;
  } else {
    return -1;
  }
  if (a[k] == 1.0) return 2 * k;
  if (a[k] == -1.0) return 2 * k + 1;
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
  for (int blk = 0; blk < count; ++blk)
    n += blocks[blk].n;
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

/// Monotone substitute for atan2 in [0, 4) (cheaper, enough for sorting by angle).
double pseudoAngle(double x, double y) {
  const double r = std::abs(x) + std::abs(y);
  if (r == 0.0) return 0.0;
  const double t = x / r;
  return y >= 0.0 ? 1.0 - t : 3.0 + t;
}

/// Initial capacity of the clipping buffers (a box with a dozen chamfers has ~30 vertices).
constexpr std::size_t kReserveVertices = 64;

/// A convex polyhedron as vertices and faces (vertex index cycles, counter-clockwise seen from
/// outside, each tagged with the plane it lies on), clipped by one half-space at a time.
/// Vertices within tol of a clipping plane count as on it and are kept, so planes through
/// vertices or edges do not create near-duplicate vertices.
class ClippedPolyhedron {
 public:
  /// The box [lo, hi]; planes[code] tags the face with direction code (2k: +e_k, 2k+1: -e_k).
  ClippedPolyhedron(const Vec3& lo, const Vec3& hi, const std::array<int, 6>& planes) {
    // One allocation per buffer for typical regions (box plus a dozen cuts).
    for (auto* buffer : {&verts_, &nextVerts_})
      buffer->reserve(kReserveVertices);
    for (auto* buffer : {&faceVerts_, &nextFaceVerts_})
      buffer->reserve(4 * kReserveVertices);
    for (auto* buffer : {&faceStart_, &facePlane_, &nextFaceStart_, &nextFacePlane_, &remap_}) {
      buffer->reserve(kReserveVertices);
    }
    distance_.reserve(kReserveVertices);
    cap_.reserve(kReserveVertices);
    cutEdges_.reserve(kReserveVertices);
    angle_.reserve(kReserveVertices);
    for (int v = 0; v < 8; ++v) {
      verts_.emplace_back((v & 1) ? hi.x() : lo.x(), (v & 2) ? hi.y() : lo.y(),
                          (v & 4) ? hi.z() : lo.z());
    }
    faceStart_.push_back(0);
    for (int code = 0; code < 6; ++code) {
      const int k = code / 2;
      const int bit = 1 << k;
      const int side = (code % 2 == 0) ? bit : 0;
      const int u = 1 << ((k + 1) % 3);
      const int w = 1 << ((k + 2) % 3);
      // (u, w, e_k) is right-handed, so side, +u, +u+w, +w runs counter-clockwise seen from +e_k.
      std::array<int, 4> cycle{side, side | u, side | u | w, side | w};
      if (code % 2 == 1) std::swap(cycle[1], cycle[3]);
      faceVerts_.insert(faceVerts_.end(), cycle.begin(), cycle.end());
      faceStart_.push_back(static_cast<int>(faceVerts_.size()));
      facePlane_.push_back(planes[code]);
    }
  }

  /// Keeps the part with n . x <= offset + tol; the cap face gets tag `plane`. Returns false
  /// once nothing is left.
  bool clip(const Vec3& n, double offset, int plane, double tol) {
    const int count = static_cast<int>(verts_.size());
    if (count == 0) return false;
    distance_.resize(verts_.size());
    int outside = 0;
    for (int v = 0; v < count; ++v) {
      distance_[v] = n.dot(verts_[v]) - offset;
      outside += distance_[v] > tol ? 1 : 0;
    }
    if (outside == 0) return true;
    if (outside == count) {
      verts_.clear();
      faceVerts_.clear();
      faceStart_.assign(1, 0);
      facePlane_.clear();
      return false;
    }
    remap_.assign(verts_.size(), -1);
    nextVerts_.clear();
    cap_.clear();
    for (int v = 0; v < count; ++v) {
      if (distance_[v] > tol) continue;
      remap_[v] = static_cast<int>(nextVerts_.size());
      if (distance_[v] >= -tol) cap_.push_back(remap_[v]);
      nextVerts_.push_back(verts_[v]);
    }
    cutEdges_.clear();
    nextFaceVerts_.clear();
    nextFaceStart_.assign(1, 0);
    nextFacePlane_.clear();
    for (int f = 0; f + 1 < static_cast<int>(faceStart_.size()); ++f) {
      const int begin = faceStart_[f];
      const int end = faceStart_[f + 1];
      const std::size_t start = nextFaceVerts_.size();
      for (int k = begin; k < end; ++k) {
        const int u = faceVerts_[k];
        const int w = faceVerts_[k + 1 == end ? begin : k + 1];
        const bool inU = distance_[u] <= tol;
        const bool inW = distance_[w] <= tol;
        if (inU) nextFaceVerts_.push_back(remap_[u]);
        // A crossing needs a new vertex only if its inside end is strictly inside.
        if (inU != inW && std::min(distance_[u], distance_[w]) < -tol) {
          nextFaceVerts_.push_back(cutVertex(u, w));
        }
      }
      if (nextFaceVerts_.size() - start < 3) {
        nextFaceVerts_.resize(start);
        continue;
      }
      nextFaceStart_.push_back(static_cast<int>(nextFaceVerts_.size()));
      nextFacePlane_.push_back(facePlane_[f]);
    }
    if (cap_.size() >= 3) addCap(n, plane);
    verts_.swap(nextVerts_);
    faceVerts_.swap(nextFaceVerts_);
    faceStart_.swap(nextFaceStart_);
    facePlane_.swap(nextFacePlane_);
    return true;
  }

  const std::vector<Vec3>& vertices() const { return verts_; }
  int faceCount() const { return static_cast<int>(facePlane_.size()); }
  int facePlane(int f) const { return facePlane_[f]; }
  /// Area vector (normal times area) of face f.
  Vec3 faceAreaVector(int f) const {
    const int begin = faceStart_[f];
    const Vec3& p0 = verts_[faceVerts_[begin]];
    Vec3 area = Vec3::Zero();
    for (int k = begin + 1; k + 1 < faceStart_[f + 1]; ++k) {
      area += (verts_[faceVerts_[k]] - p0).cross(verts_[faceVerts_[k + 1]] - p0);
    }
    return 0.5 * area;
  }

 private:
  /// The vertex where edge (u, w) crosses the plane, shared by the edge's two faces.
  int cutVertex(int u, int w) {
    const int lo = std::min(u, w);
    const int hi = std::max(u, w);
    for (const auto& e : cutEdges_) {
      if (e[0] == lo && e[1] == hi) return e[2];
    }
    VOXROAD_ASSERT(distance_[lo] * distance_[hi] < 0.0, "clipped edge does not cross the plane");
    const double t = distance_[lo] / (distance_[lo] - distance_[hi]);
    const int index = static_cast<int>(nextVerts_.size());
    nextVerts_.push_back(verts_[lo] + t * (verts_[hi] - verts_[lo]));
    cap_.push_back(index);
    cutEdges_.push_back({lo, hi, index});
    return index;
  }

  /// The new face on the clipping plane: its vertices sorted by angle around their centroid,
  /// counter-clockwise seen from +n.
  void addCap(const Vec3& n, int plane) {
    Vec3 centre = Vec3::Zero();
    for (int v : cap_)
      centre += nextVerts_[v];
    centre /= static_cast<double>(cap_.size());
    int least = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(n[k]) < std::abs(n[least])) least = k;
    }
    const Vec3 u = n.cross(Vec3::Unit(least)).normalized();
    const Vec3 w = n.cross(u);
    angle_.clear();
    for (int v : cap_) {
      const Vec3 d = nextVerts_[v] - centre;
      angle_.emplace_back(pseudoAngle(d.dot(u), d.dot(w)), v);
    }
    std::sort(angle_.begin(), angle_.end());
    for (const auto& entry : angle_)
      nextFaceVerts_.push_back(entry.second);
    nextFaceStart_.push_back(static_cast<int>(nextFaceVerts_.size()));
    nextFacePlane_.push_back(plane);
  }

  std::vector<Vec3> verts_;
  std::vector<int> faceVerts_;
  std::vector<int> faceStart_;
  std::vector<int> facePlane_;
  std::vector<Vec3> nextVerts_;
  std::vector<int> nextFaceVerts_;
  std::vector<int> nextFaceStart_;
  std::vector<int> nextFacePlane_;
  std::vector<double> distance_;
  std::vector<int> remap_;
  std::vector<int> cap_;
  std::vector<std::array<int, 3>> cutEdges_;
  std::vector<std::pair<double, int>> angle_;
};

/// The polytope A x <= b clipped out of its bounding box, in the local frame. Plane tags are
/// row indices, or m + code for a bounding-box face that is not a row.
struct LocalPolyhedron {
  Vec3 origin = Vec3::Zero();
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3::Zero();
  std::vector<double> offset;              ///< Local offsets of the rows, then of the 6 box faces.
  std::optional<ClippedPolyhedron> shape;  ///< Empty if the polytope is.
};

LocalPolyhedron clipPolytope(const HPolytope::Matrix& A, const Eigen::VectorXd& b, double tol) {
  const int m = static_cast<int>(b.size());
  const RowBlock block{A.data(), b.data(), m};
  const AxisRows axes = axisRows(&block, 1);
  LocalPolyhedron out;
  out.origin = frameOrigin(&block, 1, axes);
  out.offset.resize(static_cast<std::size_t>(m) + 6);
  for (int i = 0; i < m; ++i)
    out.offset[i] = b[i] - rowOf(A.data(), i).dot(out.origin);
  if (!localBounds(A.data(), out.offset.data(), m, axes, out.lo, out.hi)) return out;
  std::array<int, 6> planes{};
  for (int code = 0; code < 6; ++code) {
    const int k = code / 2;
    out.offset[m + code] = code % 2 == 0 ? out.hi[k] : -out.lo[k];
    planes[code] = axes.complete() ? axes.row[code] : m + code;
  }
  out.shape.emplace(out.lo, out.hi, planes);
  for (int i = 0; i < m; ++i) {
    if (!out.shape->clip(rowOf(A.data(), i), out.offset[i], i, tol)) {
      out.shape.reset();
      break;
    }
  }
  return out;
}

/// The tightest axis rows of a polytope and the origin of its local frame.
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
/// the offset of dropped rows (and of the row under test) set to +inf, so that the O(m) witness
/// checks are short branch-light loops. Rows sharing a normal are linked in circular lists and
/// the tightest alive axis rows are tracked, so most rows are settled by O(m) checks and only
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
        slack_(m_),
        code_(m_),
        sameNext_(m_),
        alive_(m_),
        lpRows_(3 * (m_ + 1)),
        lpRhs_(m_ + 1) {
    for (int i = 0; i < m_; ++i) {
      code_[i] = axisCode(rowPtr(a_, i));
      axes_.consider(code_[i], i, b[i]);
    }
    const RowBlock block{a_, b.data(), m_};
    const Vec3 origin = frameOrigin(&block, 1, axes_);
    double scale = 1.0;
    SmallBuffer<int, kStackRows> representatives(m_);
    int groups = 0;
    std::array<int, 6> axisGroup{-1, -1, -1, -1, -1, -1};
    for (int i = 0; i < m_; ++i) {
      const double* ai = rowPtr(a_, i);
      nx_[i] = ai[0];
      ny_[i] = ai[1];
      nz_[i] = ai[2];
      local_[i] = b[i] - (ai[0] * origin[0] + ai[1] * origin[1] + ai[2] * origin[2]);
      offset_[i] = local_[i];
      scale = std::max(scale, std::abs(local_[i]));
      alive_[i] = 1;
      // Circular list of the rows sharing a normal (axis rows: sharing a direction code).
      int rep = code_[i] >= 0 ? axisGroup[code_[i]] : -1;
      for (int g = 0; g < groups && rep < 0 && code_[i] < 0; ++g) {
        const int r = representatives[g];
        if (std::abs(nx_[r] - ai[0]) <= kSameNormalTol &&
            std::abs(ny_[r] - ai[1]) <= kSameNormalTol &&
            std::abs(nz_[r] - ai[2]) <= kSameNormalTol) {
          rep = r;
        }
      }
      if (rep < 0) {
        sameNext_[i] = i;
        if (code_[i] >= 0) {
          axisGroup[code_[i]] = i;
        } else {
          representatives[groups++] = i;
        }
      } else {
        sameNext_[i] = sameNext_[rep];
        sameNext_[rep] = i;
      }
    }
    for (int code = 0; code < 6; ++code) {
      if (axes_.row[code] >= 0) axes_.offset[code] = local_[axes_.row[code]];
    }
    box_ = axes_.complete();
    margin_ = kWitnessMarginRel * scale;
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
        box_ = axes_.complete();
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
    const Vec3 centre = box_ ? Vec3(0.5 * (axes_.loVec() + axes_.hiVec())) : Vec3::Zero();
    Vec3 deepest = centre;
    if (box_ && code_[i] < 0) {
      for (int k = 0; k < 3; ++k) {
        if (ai[k] != 0.0) deepest[k] = ai[k] > 0.0 ? axes_.hi(k) : axes_.lo(k);
      }
      if (ai.dot(deepest) <= bi + tol_) return true;
    }
    // 3. Witness search just outside the plane, on a_i . x = bi + 2 tol: a point there with
    //    slack >= margin in every other alive row proves the maximum exceeds bi + tol. The
    //    base point is, for a chamfer, on the segment from the deepest box point towards the
    //    box centre (the middle of its facet when it cuts a box edge), else the foot of the
    //    perpendicular from the box centre (a face centre). Then two lines through it.
    const double target = bi + kWitnessStepTolerances * tol_;
    Vec3 base = centre + (target - ai.dot(centre)) * ai;
    const double drop = ai.dot(deepest - centre);
    if (code_[i] < 0 && drop > 0.0) {
      base = deepest + ((ai.dot(deepest) - target) / drop) * (centre - deepest);
    }
    if (ai.dot(base) - bi > tol_) {
      if (slacksAt(base)) return false;
      // Across and along the box edge a chamfer cuts (the axis a_i lacks); the two other axes
      // for a box face; an orthonormal pair in the plane otherwise.
      int least = 0;
      for (int k = 1; k < 3; ++k) {
        if (std::abs(ai[k]) < std::abs(ai[least])) least = k;
      }
      const Vec3 along = ai[least] == 0.0 ? Vec3(Vec3::Unit(least))
                                          : Vec3(ai.cross(Vec3::Unit(least)).normalized());
      const Vec3 across = ai.cross(along);
      if (lineHasWitness(across) || lineHasWitness(along)) return false;
    }
    // 4. Certificate from the box and one other row (a chamfer hidden behind a deeper one).
    if (box_ && code_[i] < 0) {
      for (int j = 0; j < m_; ++j) {
        if (j != i && alive_[j] && code_[j] < 0 && boxAndRowBound(ai, j) <= bi + tol_) return true;
      }
    }
    return !lpIrredundant(i);
  }

  /// Upper bound of a . x over the alive box cut by row j, by LP duality: the minimum over
  /// lambda >= 0 of lambda b_j + max over the box of (a - lambda a_j) . x, a convex piecewise
  /// linear function whose minimum lies at 0 or where a component of a - lambda a_j vanishes.
  /// +inf if the box misses row j's half-space (the LP would be infeasible).
  double boxAndRowBound(const Eigen::Map<const Vec3>& a, int j) const {
    const double c[3] = {nx_[j], ny_[j], nz_[j]};
    double lowest = 0.0;
    for (int k = 0; k < 3; ++k)
      lowest += c[k] * (c[k] > 0.0 ? axes_.lo(k) : axes_.hi(k));
    if (lowest > local_[j]) return kInfinity;
    const auto dual = [&](double lambda) {
      double value = lambda * local_[j];
      for (int k = 0; k < 3; ++k) {
        const double w = a[k] - lambda * c[k];
        value += w * (w > 0.0 ? axes_.hi(k) : axes_.lo(k));
      }
      return value;
    };
    double best = dual(0.0);
    for (int k = 0; k < 3; ++k) {
      if (c[k] != 0.0 && a[k] / c[k] > 0.0) best = std::min(best, dual(a[k] / c[k]));
    }
    return best;
  }

  /// Stores in slack_ the slack minus margin of every row at y (+inf for dropped rows and the
  /// row under test); true if all are >= 0.
  bool slacksAt(const Vec3& y) {
    using Array = Eigen::Map<Eigen::ArrayXd>;
    Array slack(slack_.data(), m_);
    slack = Array(offset_.data(), m_) - margin_ -
            (Array(nx_.data(), m_) * y[0] + Array(ny_.data(), m_) * y[1] +
             Array(nz_.data(), m_) * y[2]);
    return slack.minCoeff() >= 0.0;
  }

  /// Whether base + t d has slack >= margin in every other alive row for some t, given the
  /// slacks at base in slack_: the admissible interval of t must be non-empty.
  bool lineHasWitness(const Vec3& d) const {
    const double* nx = nx_.data();
    const double* ny = ny_.data();
    const double* nz = nz_.data();
    const double* slack = slack_.data();
    const double d0 = d[0];
    const double d1 = d[1];
    const double d2 = d[2];
    double tMin = -kInfinity;
    double tMax = kInfinity;
    for (int j = 0; j < m_; ++j) {
      const double slope = nx[j] * d0 + ny[j] * d1 + nz[j] * d2;
      if (slope > kParallelSlope) {
        tMax = std::min(tMax, slack[j] / slope);
      } else if (slope < -kParallelSlope) {
        tMin = std::max(tMin, slack[j] / slope);
      } else if (slack[j] < 0.0) {
        return false;
      }
    }
    return tMin <= tMax;
  }

  /// 5. The LP max a_i . x over the other alive rows and the cap; true if it exceeds bi + tol.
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
    const lp::Result r =
        lp::detail::solve<3>(lpRows_.data(), lpRhs_.data(), n, Vec3(ai), warmBasis);
    // Infeasible others: the polytope is empty, and keeping the row keeps it empty.
    return !(r.status == lp::Status::kOptimal && r.value <= bi + tol_);
  }

  const double* a_;
  int m_;
  double tol_;
  double margin_ = 0.0;
  bool box_ = false;
  int kept_ = 0;
  SmallBuffer<double, kStackRows> local_;
  SmallBuffer<double, kStackRows> nx_;
  SmallBuffer<double, kStackRows> ny_;
  SmallBuffer<double, kStackRows> nz_;
  SmallBuffer<double, kStackRows> offset_;  ///< local_ for alive rows, +inf otherwise
  SmallBuffer<double, kStackRows> slack_;   ///< slack minus margin at the witness base point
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

HPolytope HPolytope::fromUnitRows(const Matrix& A, const Eigen::VectorXd& b) {
  VOXROAD_ASSERT(A.rows() == b.size(), "HPolytope::fromUnitRows: one offset per row");
  for (int i = 0; i < A.rows(); ++i) {
    VOXROAD_ASSERT(std::abs(A.row(i).norm() - 1.0) <= 1e-9,
                   detail::concat("HPolytope::fromUnitRows: row ", i, " is not unit"));
  }
  HPolytope p;
  p.A_ = A;
  p.b_ = b;
  return p;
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
  std::vector<bool> keep(static_cast<std::size_t>(rows()));
  for (int i = 0; i < rows(); ++i)
    keep[static_cast<std::size_t>(i)] = pass.alive(i);
  return selectRows(keep);
}

HPolytope HPolytope::selectRows(const std::vector<bool>& keep) const {
  VOXROAD_ASSERT(keep.size() == static_cast<std::size_t>(rows()),
                 "HPolytope::selectRows: one entry per row");
  const auto kept = static_cast<int>(std::count(keep.begin(), keep.end(), true));
  HPolytope out;
  out.A_.resize(kept, 3);
  out.b_.resize(kept);
  int row = 0;
  for (int i = 0; i < rows(); ++i) {
    if (!keep[static_cast<std::size_t>(i)]) continue;
    out.A_.row(row) = A_.row(i);
    out.b_[row] = b_[i];
    ++row;
  }
  return out;
}

std::vector<Eigen::Vector3d> HPolytope::vertices(double tol) const {
  const LocalPolyhedron poly = clipPolytope(A_, b_, tol);
  if (!poly.shape) return {};
  std::vector<Vec3> candidates = poly.shape->vertices();
  std::sort(candidates.begin(), candidates.end(), [](const Vec3& p, const Vec3& q) {
    return std::lexicographical_compare(p.data(), p.data() + 3, q.data(), q.data() + 3);
  });
  const double mergeTol = std::max(tol, kMergeRel * std::max(1.0, (poly.hi - poly.lo).norm()));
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
  for (Vec3& p : result)
    p += poly.origin;
  return result;
}

double HPolytope::volume() const {
  const LocalPolyhedron poly = clipPolytope(A_, b_, kGeometryTolerance);
  if (!poly.shape) return 0.0;
  // Divergence theorem: sum over faces of (offset of the face plane in the local frame) times
  // (face area) / 3.
  double volume = 0.0;
  for (int f = 0; f < poly.shape->faceCount(); ++f) {
    const int plane = poly.shape->facePlane(f);
    Vec3 normal = Vec3::Zero();
    if (plane < rows()) {
      normal = rowOf(A_.data(), plane);
    } else {
      const int code = plane - rows();
      normal[code / 2] = code % 2 == 0 ? 1.0 : -1.0;
    }
    volume += poly.offset[plane] * normal.dot(poly.shape->faceAreaVector(f)) / 3.0;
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

namespace {

/// Half-width of the slab that bounds the prism of discInPlane (metres): far above any region's
/// size, so that it only caps the radius of an unbounded patch.
constexpr double kDiscCap = 1e3;

/// Without an LP, for a plane m . x = c normal to an axis: the disc at the centre of the
/// rectangle that the rows along the plane's two axes bound, of the largest radius the other
/// (in-plane) rows leave it. nullopt when the rows do not bound such a rectangle or the disc is
/// not larger than min_radius_m (the LP then decides). Side by side boxes, most contacts, end
/// here.
std::optional<Witness> axisPlaneDisc(const Vec3& m, double c, const HPolytope::Matrix& rows,
                                     const Eigen::VectorXd& rhs, double min_radius_m) {
  int axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(m[k]) == 1.0) axis = k;
  }
  if (axis < 0) return std::nullopt;
  Vec3 lo = Vec3::Constant(-std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(std::numeric_limits<double>::infinity());
  for (int i = 0; i < rows.rows(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const double n = rows(i, k);
      if (k == axis || std::abs(n) != 1.0) continue;
      if (n > 0.0) {
        hi[k] = std::min(hi[k], rhs[i]);
      } else {
        lo[k] = std::max(lo[k], -rhs[i]);
      }
    }
  }
  // Irredundant rows need not hold both axis rows of an axis: then the LP decides.
  for (int k = 0; k < 3; ++k) {
    if (k != axis && !(std::isfinite(lo[k]) && std::isfinite(hi[k]))) return std::nullopt;
  }
  Vec3 point = 0.5 * (lo + hi);
  point[axis] = c * m[axis];
  double radius = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (k != axis) radius = std::min(radius, 0.5 * (hi[k] - lo[k]));
  }
  for (int i = 0; i < rows.rows() && radius > min_radius_m; ++i) {
    const Vec3 n = rows.row(i).transpose();
    radius = std::min(radius, (rhs[i] - n.dot(point)) / n.norm());
  }
  if (!(radius > min_radius_m)) return std::nullopt;
  VOXROAD_ASSERT(point.allFinite(), "axisPlaneDisc: a disc centre that is not finite");
  return Witness{point, radius};
}

/// The largest disc in the plane m . x = c (the facet plane of row `skip_a` of `a` and, with
/// the opposite normal, of row `skip_b` of `b`) inside the other rows of both. Each row
/// n . x <= d restricted to the plane is (n - (n . m) m) . x <= d - (n . m) c: a prism along m,
/// whose largest ball, in a slab around the plane, is the disc moved along m.
std::optional<Witness> discInPlane(const HPolytope& a, int skip_a, const HPolytope& b, int skip_b,
                                   double min_radius_m) {
  constexpr double tol = kGeometryTolerance;
  const Vec3 m = a.A().row(skip_a).transpose();
  const double c = a.b()[skip_a];
  HPolytope::Matrix rows(a.rows() + b.rows(), 3);
  Eigen::VectorXd rhs(a.rows() + b.rows());
  int count = 0;
  for (const HPolytope* p : {&a, &b}) {
    const int skip = p == &a ? skip_a : skip_b;
    for (int k = 0; k < p->rows(); ++k) {
      if (k == skip) continue;
      const Vec3 n = p->A().row(k).transpose();
      const double along = n.dot(m);
      const Vec3 in_plane = n - along * m;
      const double offset = p->b()[k] - along * c;
      if (in_plane.norm() < 1e-9) {
        if (offset < -tol) return std::nullopt;  // a row parallel to the plane excludes it
        continue;
      }
      rows.row(count) = in_plane.transpose();
      rhs[count++] = offset;
    }
  }
  if (std::optional<Witness> disc =
          axisPlaneDisc(m, c, rows.topRows(count), rhs.head(count), min_radius_m)) {
    if (a.contains(disc->point, tol) && b.contains(disc->point, tol)) return disc;
  }
  rows.row(count) = m.transpose();
  rhs[count++] = c + kDiscCap;
  rows.row(count) = -m.transpose();
  rhs[count++] = kDiscCap - c;
  const ChebyshevBall ball = HPolytope(rows.topRows(count), rhs.head(count)).chebyshevCentre();
  if (!(ball.radius_m > min_radius_m)) return std::nullopt;
  const Vec3 point = ball.centre - (m.dot(ball.centre) - c) * m;
  if (!a.contains(point, tol) || !b.contains(point, tol)) return std::nullopt;
  return Witness{point, std::min(ball.radius_m, kDiscCap)};
}

}  // namespace

std::optional<Witness> HPolytope::touches(const HPolytope& other, double min_radius_m) const {
  for (int i = 0; i < rows(); ++i) {
    for (int j = 0; j < other.rows(); ++j) {
      if ((A_.row(i) + other.A_.row(j)).squaredNorm() > 1e-18 ||
          std::abs(b_[i] + other.b_[j]) > kGeometryTolerance) {
        continue;
      }
      if (std::optional<Witness> disc = discInPlane(*this, i, other, j, min_radius_m)) {
        return disc;
      }
    }
  }
  return std::nullopt;
}

bool isPrism(const HPolytope& polytope) {
  for (int r = 0; r < polytope.rows(); ++r) {
    const bool vertical = polytope.A()(r, 2) == 0.0;
    const bool horizontal = polytope.A()(r, 0) == 0.0 && polytope.A()(r, 1) == 0.0;
    if (!vertical && !horizontal) return false;
  }
  return true;
}

}  // namespace voxroad
