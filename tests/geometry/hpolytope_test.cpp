#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <vector>

#include "geometry/brute_force.hpp"
#include "geometry/lp.hpp"
#include "voxroad/geometry/hpolytope.hpp"

namespace voxroad {
namespace {

using Vec3 = Eigen::Vector3d;
using test::bruteForceVertices;
using test::facetRows;
using test::randomChamferedBox;

AlignedBox makeBox(const Vec3& lo, const Vec3& hi) {
  AlignedBox box;
  box.lo = lo;
  box.hi = hi;
  return box;
}

HPolytope unitCube() {
  return HPolytope::fromBox(makeBox(Vec3::Zero(), Vec3::Ones()));
}

/// p and q stacked.
HPolytope stacked(const HPolytope& p, const HPolytope& q) {
  HPolytope::Matrix A(p.rows() + q.rows(), 3);
  Eigen::VectorXd b(p.rows() + q.rows());
  A << p.A(), q.A();
  b << p.b(), q.b();
  return HPolytope(A, b);
}

/// Indices (into p) of the rows of r, which must be rows of p in order.
std::vector<int> keptRows(const HPolytope& p, const HPolytope& r) {
  std::vector<int> kept;
  int j = 0;
  for (int i = 0; i < p.rows() && j < r.rows(); ++i) {
    if (p.A().row(i) == r.A().row(j) && p.b()[i] == r.b()[j]) {
      kept.push_back(i);
      ++j;
    }
  }
  EXPECT_EQ(j, r.rows()) << "removeRedundant returned a row that is not in the input order";
  return kept;
}

/// Every point of `got` is within tol of one of `want` and vice versa.
void expectSameSets(const std::vector<Vec3>& got, const std::vector<Vec3>& want, double tol) {
  EXPECT_EQ(got.size(), want.size());
  for (const auto& w : want) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& g : got)
      best = std::min(best, (g - w).norm());
    EXPECT_LE(best, tol) << "missing vertex " << w.transpose();
  }
  for (const auto& g : got) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& w : want)
      best = std::min(best, (g - w).norm());
    EXPECT_LE(best, tol) << "spurious vertex " << g.transpose();
  }
}

/// The ball (c, r) lies in p: a_i . c + r <= b_i + tol for every row.
bool ballInside(const HPolytope& p, const Vec3& c, double r, double tol) {
  for (int i = 0; i < p.rows(); ++i) {
    if (p.A().row(i).dot(c) + r > p.b()[i] + tol) return false;
  }
  return true;
}

/// Chebyshev radius by brute force over all 4-row subsets of the (x, r) LP.
double bruteForceRadius(const HPolytope& p) {
  Eigen::MatrixXd A(p.rows(), 4);
  A << p.A(), Eigen::VectorXd::Ones(p.rows());
  Eigen::VectorXd c = Eigen::Vector4d(0, 0, 0, 1);
  return test::bruteForceLp(A, p.b(), c).value;
}

// ---- construction, contains ----

TEST(HPolytope, ConstructorNormalisesRows) {
  HPolytope::Matrix A(2, 3);
  A << 2, 0, 0, 0, 3, 4;
  const HPolytope p(A, Eigen::Vector2d(4, 10));
  EXPECT_TRUE(p.A().row(0).isApprox(Eigen::RowVector3d(1, 0, 0)));
  EXPECT_TRUE(p.A().row(1).isApprox(Eigen::RowVector3d(0, 0.6, 0.8)));
  EXPECT_DOUBLE_EQ(p.b()[0], 2.0);
  EXPECT_DOUBLE_EQ(p.b()[1], 2.0);
}

TEST(HPolytope, AddHalfspaceNormalises) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 1, 0), 3.0);
  ASSERT_EQ(p.rows(), 7);
  EXPECT_NEAR(p.A().row(6).norm(), 1.0, 1e-15);
  EXPECT_NEAR(p.b()[6], 3.0 / std::sqrt(2.0), 1e-15);
}

TEST(HPolytope, FromBoxRowOrderAndContains) {
  const HPolytope p = HPolytope::fromBox(makeBox(Vec3(-1, 2, 3), Vec3(1, 4, 7)));
  ASSERT_EQ(p.rows(), 6);
  EXPECT_EQ(p.A().row(0), Eigen::RowVector3d(1, 0, 0));
  EXPECT_EQ(p.A().row(3), Eigen::RowVector3d(0, -1, 0));
  EXPECT_EQ(p.b()[3], -2.0);
  EXPECT_TRUE(p.contains(Vec3(0, 3, 5)));
  EXPECT_TRUE(p.contains(Vec3(1, 4, 7)));          // corner
  EXPECT_TRUE(p.contains(Vec3(1 + 5e-10, 4, 7)));  // within the default tolerance
  EXPECT_FALSE(p.contains(Vec3(1 + 2e-9, 4, 7)));
  EXPECT_TRUE(p.contains(Vec3(1.05, 4, 7), 0.1));
  EXPECT_FALSE(p.contains(Vec3(0, 1.9, 5)));
}

TEST(HPolytopeDeathTest, ZeroNormalIsRejected) {
  HPolytope::Matrix A(1, 3);
  A << 0, 0, 0;
  EXPECT_DEATH(HPolytope(A, Eigen::VectorXd::Ones(1)), "zero or non-finite normal");
  HPolytope p = unitCube();
  EXPECT_DEATH(p.addHalfspace(Vec3::Zero(), 1.0), "zero or non-finite normal");
}

// ---- Chebyshev centre ----

TEST(HPolytope, ChebyshevCentreOfBox) {
  const ChebyshevBall ball =
      HPolytope::fromBox(makeBox(Vec3(1, 2, 3), Vec3(5, 3, 9))).chebyshevCentre();
  EXPECT_NEAR(ball.radius_m, 0.5, 1e-12);
  EXPECT_NEAR(ball.centre.y(), 2.5, 1e-12);
  EXPECT_TRUE(ballInside(HPolytope::fromBox(makeBox(Vec3(1, 2, 3), Vec3(5, 3, 9))), ball.centre,
                         ball.radius_m, 1e-12));
}

TEST(HPolytope, ChebyshevCentreOfChamferedCube) {
  // [0, 2]^3 with x + y <= 3: by symmetry the centre is (c, c, z) with r = c and
  // r = (3 - 2c) / sqrt(2), so r = 3 / (2 + sqrt(2)).
  HPolytope p = HPolytope::fromBox(makeBox(Vec3::Zero(), Vec3::Constant(2)));
  p.addHalfspace(Vec3(1, 1, 0), 3.0);
  const ChebyshevBall ball = p.chebyshevCentre();
  const double r = 3.0 / (2.0 + std::sqrt(2.0));
  EXPECT_NEAR(ball.radius_m, r, 1e-12);
  EXPECT_NEAR(ball.centre.x(), r, 1e-12);
  EXPECT_NEAR(ball.centre.y(), r, 1e-12);
  EXPECT_TRUE(ballInside(p, ball.centre, ball.radius_m, 1e-12));
}

TEST(HPolytope, ChebyshevCentreWithoutAxisRows) {
  // Regular tetrahedron with inradius 1 around (10, -20, 30).
  const Vec3 centre(10, -20, 30);
  HPolytope::Matrix A(4, 3);
  A << 1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1;
  Eigen::VectorXd b(4);
  for (int i = 0; i < 4; ++i)
    b[i] = A.row(i).norm() + A.row(i).dot(centre);
  const ChebyshevBall ball = HPolytope(A, b).chebyshevCentre();
  EXPECT_NEAR(ball.radius_m, 1.0, 1e-12);
  EXPECT_LE((ball.centre - centre).norm(), 1e-11);
}

TEST(HPolytope, ChebyshevRadiusIsNegativeForEmptyPolytope) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(-1, -1, -1), -3.5);  // x + y + z >= 3.5
  EXPECT_LT(p.chebyshevCentre().radius_m, 0.0);
  // Inverted box: x in [1, 0].
  EXPECT_NEAR(HPolytope::fromBox(makeBox(Vec3(1, 0, 0), Vec3(0, 1, 1))).chebyshevCentre().radius_m,
              -0.5, 1e-12);
}

TEST(HPolytope, ChebyshevCentreOfRandomPolytopesIsOptimal) {
  std::mt19937 rng(4242);
  for (int trial = 0; trial < 150; ++trial) {
    const Vec3 offset = trial % 2 == 0 ? Vec3::Zero() : Vec3(8192.25, -4096.5, 1024.125);
    const HPolytope p = randomChamferedBox(rng, offset, trial % 8);
    const ChebyshevBall ball = p.chebyshevCentre();
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    EXPECT_TRUE(ballInside(p, ball.centre, ball.radius_m, 1e-9));
    // The brute force runs in world coordinates: its own rounding dominates far out.
    EXPECT_NEAR(ball.radius_m, bruteForceRadius(p), offset.isZero() ? 1e-10 : 1e-8);
  }
}

TEST(HPolytopeDeathTest, ChebyshevCentreOfHalfspaceAsserts) {
  HPolytope p;
  p.addHalfspace(Vec3(0, 0, 1), 1.0);
  EXPECT_DEATH(p.chebyshevCentre(), "arbitrarily large balls");
}

// ---- removeRedundant ----

TEST(HPolytope, RemoveRedundantKeepsBoxAndDropsOutsideAndTouchingChamfers) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 1, 0), 2.5);   // misses the cube
  p.addHalfspace(Vec3(1, 1, 0), 2.0);   // exactly through the edge x = y = 1
  p.addHalfspace(Vec3(-1, 1, 0), 1.0);  // exactly through the edge x = 0, y = 1
  p.addHalfspace(Vec3(1, 1, 1), 3.0);   // exactly through the corner (1, 1, 1)
  p.addHalfspace(Vec3(0, 1, 1), 1.5);   // cuts the edge y = z = 1
  const HPolytope r = p.removeRedundant();
  EXPECT_EQ(keptRows(p, r), (std::vector<int>{0, 1, 2, 3, 4, 5, 10}));
}

TEST(HPolytope, RemoveRedundantDuplicatesKeepTheFirst) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(0, 0, 1), 1.0);          // exact duplicate of row 4
  p.addHalfspace(Vec3(0, 0, 3), 3.0 + 1e-12);  // scaled near-duplicate of row 4
  p.addHalfspace(Vec3(1, 1, 0), 1.5);          // a chamfer ...
  p.addHalfspace(Vec3(2, 2, 0), 3.0);          // ... and its scaled duplicate
  const HPolytope r = p.removeRedundant();
  EXPECT_EQ(keptRows(p, r), (std::vector<int>{0, 1, 2, 3, 4, 5, 8}));
}

TEST(HPolytope, RemoveRedundantPrefersTheTighterOfParallelRows) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 0, 0), 1.0 - 1e-3);  // tighter than row 0
  const HPolytope r = p.removeRedundant();
  EXPECT_EQ(keptRows(p, r), (std::vector<int>{1, 2, 3, 4, 5, 6}));
  // A sliver thinner than the tolerance does not count.
  HPolytope q = unitCube();
  q.addHalfspace(Vec3(1, 0, 0), 1.0 - 1e-10);
  EXPECT_EQ(keptRows(q, q.removeRedundant()), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(keptRows(q, q.removeRedundant(1e-11)), (std::vector<int>{1, 2, 3, 4, 5, 6}));
}

TEST(HPolytope, RemoveRedundantDropsFacesCutAwayByChamfers) {
  // x + y <= 0.5 on the unit cube removes the faces x = 1 and y = 1 entirely.
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 1, 0), 0.5);
  EXPECT_EQ(keptRows(p, p.removeRedundant()), (std::vector<int>{1, 3, 4, 5, 6}));
}

TEST(HPolytope, RemoveRedundantPyramidWithManyPlanesThroughApex) {
  // Square pyramid with apex (0, 0, 1) and base [-1, 1]^2 x {0}, plus planes through the apex
  // that touch the pyramid only there, and a redundant box around it.
  HPolytope p;
  p.addHalfspace(Vec3(0, 0, -1), 0.0);
  for (const Vec3& n : {Vec3(1, 0, 1), Vec3(-1, 0, 1), Vec3(0, 1, 1), Vec3(0, -1, 1)}) {
    p.addHalfspace(n, 1.0);
  }
  for (const Vec3& n : {Vec3(0, 0, 1), Vec3(1, 1, 2), Vec3(-1, 1, 3), Vec3(0.5, -0.5, 1)}) {
    p.addHalfspace(n, n.z());  // through the apex, outside the pyramid elsewhere
  }
  p.addHalfspace(Vec3(1, 0, 1), 1.0);  // duplicate lateral face
  const HPolytope r = p.removeRedundant();
  EXPECT_EQ(keptRows(p, r), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(r.vertices().size(), 5u);
}

TEST(HPolytope, RemoveRedundantMatchesFacetsFromVertexEnumeration) {
  std::mt19937 rng(2718);
  int dropped = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 offset = trial % 3 == 0 ? Vec3(4096.5, 1024.25, -2048.0) : Vec3::Zero();
    const HPolytope p = randomChamferedBox(rng, offset, trial % 13);
    const auto verts = bruteForceVertices(p);
    const std::vector<int> expected = facetRows(p, verts);
    const HPolytope r = p.removeRedundant();
    SCOPED_TRACE(testing::Message() << "trial " << trial << "\nA=\n"
                                    << p.A() << "\nb=\n"
                                    << p.b().transpose());
    EXPECT_EQ(keptRows(p, r), expected);
    dropped += p.rows() - r.rows();
    // Dropping rows must not change the polytope: same vertices.
    expectSameSets(r.vertices(), verts, 1e-7);
  }
  EXPECT_GT(dropped, 200);  // the generator makes many redundant rows
}

TEST(HPolytope, RemoveRedundantOnGeneralRandomPolytopes) {
  // Random normals: redundancy is decided by the LP, not by the axis-box shortcuts.
  std::mt19937 rng(1618);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> offset(0.5, 1.5);
  for (int trial = 0; trial < 200; ++trial) {
    HPolytope p;
    const int m = 6 + trial % 14;
    for (int i = 0; i < m; ++i)
      p.addHalfspace(Vec3(gauss(rng), gauss(rng), gauss(rng)), offset(rng));
    // Enforce boundedness with a far tetrahedron.
    for (const Vec3& n : {Vec3(1, 1, 1), Vec3(1, -1, -1), Vec3(-1, 1, -1), Vec3(-1, -1, 1)}) {
      p.addHalfspace(n, 20.0);
    }
    const auto verts = bruteForceVertices(p);
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    EXPECT_EQ(keptRows(p, p.removeRedundant()), facetRows(p, verts));
  }
}

TEST(HPolytope, RemoveRedundantOfEmptyPolytopeStaysEmpty) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(-1, -1, -1), -3.5);
  p.addHalfspace(Vec3(1, 0, 0), 5.0);
  const HPolytope r = p.removeRedundant();
  EXPECT_LE(r.rows(), p.rows());
  EXPECT_LT(r.chebyshevCentre().radius_m, 0.0);
}

TEST(HPolytope, RemoveRedundantOnUnboundedPolytope) {
  HPolytope p;
  p.addHalfspace(Vec3(1, 0, 0), 1.0);
  p.addHalfspace(Vec3(1, 0, 0), 2.0);  // implied by the first
  p.addHalfspace(Vec3(0, 1, 0), 1.0);
  p.addHalfspace(Vec3(1, 1, 0), 3.0);  // implied by the first and third
  EXPECT_EQ(keptRows(p, p.removeRedundant()), (std::vector<int>{0, 2}));
}

/// The documented definition of removeRedundant, literally: from the last row to the first,
/// drop row i if max a_i . x over the rows still kept (but i) and the cap is <= b_i + tol.
std::vector<int> referenceKeptRows(const HPolytope& p, double tol) {
  std::vector<bool> alive(static_cast<std::size_t>(p.rows()), true);
  for (int i = p.rows() - 1; i >= 0; --i) {
    std::vector<int> others;
    for (int j = 0; j < p.rows(); ++j) {
      if (j != i && alive[j]) others.push_back(j);
    }
    Eigen::MatrixXd A(others.size() + 1, 3);
    Eigen::VectorXd b(others.size() + 1);
    for (std::size_t k = 0; k < others.size(); ++k) {
      A.row(k) = p.A().row(others[k]);
      b[k] = p.b()[others[k]];
    }
    A.row(others.size()) = p.A().row(i);
    b[others.size()] = p.b()[i] + 1.0 + 2.0 * tol;
    const lp::Result r = lp::maximise(A, b, p.A().row(i).transpose());
    if (r.status == lp::Status::kOptimal && r.value <= p.b()[i] + tol) alive[i] = false;
  }
  std::vector<int> kept;
  for (int i = 0; i < p.rows(); ++i) {
    if (alive[i]) kept.push_back(i);
  }
  return kept;
}

TEST(HPolytope, RemoveRedundantShortcutsAgreeWithTheLpDefinition) {
  // The O(m) certificates and witnesses must never change a verdict of the plain LP test.
  std::mt19937 rng(31337);
  std::normal_distribution<double> gauss;
  for (int trial = 0; trial < 400; ++trial) {
    HPolytope p;
    if (trial % 2 == 0) {
      p = randomChamferedBox(rng, Vec3(0.5, -0.25, 2.0), trial % 15);
    } else {
      // Random rows around a box whose rows come last: the axis box is not the first thing seen.
      for (int i = 0; i < 4 + trial % 9; ++i) {
        p.addHalfspace(Vec3(gauss(rng), gauss(rng), gauss(rng)), 0.3 + 0.2 * std::abs(gauss(rng)));
      }
      const HPolytope box = HPolytope::fromBox(makeBox(Vec3::Constant(-0.5), Vec3::Constant(0.6)));
      p = stacked(p, box);
    }
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    EXPECT_EQ(keptRows(p, p.removeRedundant()), referenceKeptRows(p, kGeometryTolerance));
    EXPECT_EQ(keptRows(p, p.removeRedundant(1e-3)), referenceKeptRows(p, 1e-3));
  }
}

TEST(HPolytope, RemoveRedundantWithZeroTolerance) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 1, 0), 1.5);  // cuts
  p.addHalfspace(Vec3(1, 1, 0), 2.5);  // misses
  p.addHalfspace(Vec3(0, 0, 1), 1.0);  // exact duplicate: max equals b, still redundant
  EXPECT_EQ(keptRows(p, p.removeRedundant(0.0)), (std::vector<int>{0, 1, 2, 3, 4, 5, 6}));
}

TEST(HPolytope, RemoveRedundantManyTangentPlanes) {
  // 100 tangent planes of the unit sphere (every one a facet) plus 30 far planes: more rows
  // than the stack buffers hold.
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss;
  HPolytope p;
  for (int i = 0; i < 130; ++i) {
    p.addHalfspace(Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized(), i < 100 ? 1.0 : 3.0);
  }
  const HPolytope r = p.removeRedundant();
  std::vector<int> first100(100);
  for (int i = 0; i < 100; ++i)
    first100[i] = i;
  EXPECT_EQ(keptRows(p, r), first100);
  EXPECT_NEAR(p.chebyshevCentre().radius_m, 1.0, 1e-12);
  const double volume = p.volume();
  EXPECT_GT(volume, 4.0 / 3.0 * M_PI);
  EXPECT_LT(volume, 8.0);
  EXPECT_NEAR(volume, test::bruteForceVolume(p, p.vertices()), 1e-9);
}

// ---- vertices ----

TEST(HPolytope, VerticesOfBox) {
  const auto v = HPolytope::fromBox(makeBox(Vec3(1, 2, 3), Vec3(2, 4, 6))).vertices();
  ASSERT_EQ(v.size(), 8u);
  // Lexicographic order.
  EXPECT_EQ(v.front(), Vec3(1, 2, 3));
  EXPECT_EQ(v[1], Vec3(1, 2, 6));
  EXPECT_EQ(v.back(), Vec3(2, 4, 6));
  for (std::size_t i = 1; i < v.size(); ++i) {
    EXPECT_TRUE(std::lexicographical_compare(v[i - 1].data(), v[i - 1].data() + 3, v[i].data(),
                                             v[i].data() + 3));
  }
}

TEST(HPolytope, VerticesOfChamferedCubeByHand) {
  // Unit cube, edge chamfer x + y <= 1.5 and corner chamfer -x - y + z <= 0.75 (corner (0,0,1)).
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 1, 0), 1.5);
  p.addHalfspace(Vec3(-1, -1, 1), 0.75);
  const std::vector<Vec3> want = {{0, 0, 0},   {1, 0, 0},    {0, 1, 0},    {1, 0.5, 0},
                                  {0.5, 1, 0}, {1, 0.5, 1},  {0.5, 1, 1},  {1, 0, 1},
                                  {0, 1, 1},   {0.25, 0, 1}, {0, 0.25, 1}, {0, 0, 0.75}};
  expectSameSets(p.vertices(), want, 1e-14);
}

TEST(HPolytope, VerticesWithChamfersExactlyThroughEdges) {
  // Planes through cube edges and a corner must not create extra (near-duplicate) vertices.
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 1, 0), 2.0);
  p.addHalfspace(Vec3(1, -1, 0), 1.0);
  p.addHalfspace(Vec3(1, 1, 1), 3.0);
  p.addHalfspace(Vec3(-1, 0, -1), 0.0);
  expectSameSets(p.vertices(), unitCube().vertices(), 1e-15);
}

TEST(HPolytope, VerticesMatchBruteForce) {
  std::mt19937 rng(161);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 offset = trial % 2 == 0 ? Vec3::Zero() : Vec3(-8192.0, 512.5, 4096.75);
    const HPolytope p = randomChamferedBox(rng, offset, trial % 13);
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    const auto verts = p.vertices();
    expectSameSets(verts, bruteForceVertices(p), 1e-7);
    for (std::size_t i = 0; i < verts.size(); ++i) {
      EXPECT_TRUE(p.contains(verts[i], 1e-9));
      for (std::size_t j = 0; j < i; ++j)
        EXPECT_GT((verts[i] - verts[j]).norm(), 1e-9);
    }
  }
}

TEST(HPolytope, VerticesOfPolytopeWithoutAxisRows) {
  // Octahedron |x| + |y| + |z| <= 1 around (3, 4, 5).
  HPolytope p;
  for (int s = 0; s < 8; ++s) {
    const Vec3 n((s & 1) ? 1 : -1, (s & 2) ? 1 : -1, (s & 4) ? 1 : -1);
    p.addHalfspace(n, 1.0 + n.dot(Vec3(3, 4, 5)));
  }
  const std::vector<Vec3> want = {{2, 4, 5}, {4, 4, 5}, {3, 3, 5}, {3, 5, 5}, {3, 4, 4}, {3, 4, 6}};
  expectSameSets(p.vertices(), want, 1e-14);
  EXPECT_NEAR(p.volume(), 4.0 / 3.0, 1e-14);
}

TEST(HPolytope, VerticesOfEmptyPolytope) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(-1, -1, -1), -3.5);
  EXPECT_TRUE(p.vertices().empty());
  EXPECT_EQ(p.volume(), 0.0);
  HPolytope q;  // no axis rows: the bounds LP finds it empty
  q.addHalfspace(Vec3(1, 1, 1), -1.0);
  q.addHalfspace(Vec3(-1, -1, -1), -1.0);
  for (const Vec3& n : {Vec3(1, -1, 0), Vec3(-1, 1, 0), Vec3(0, 1, -1), Vec3(0, -1, 1)}) {
    q.addHalfspace(n, 1.0);
  }
  EXPECT_TRUE(q.vertices().empty());
}

TEST(HPolytopeDeathTest, VerticesOfUnboundedPolytopeAsserts) {
  HPolytope p;
  p.addHalfspace(Vec3(1, 0, 0), 1.0);
  EXPECT_DEATH(p.vertices(), "unbounded");
}

// ---- volume ----

TEST(HPolytope, VolumeOfBox) {
  EXPECT_NEAR(HPolytope::fromBox(makeBox(Vec3(1, 2, 3), Vec3(2, 4, 6))).volume(), 6.0, 1e-14);
  EXPECT_NEAR(HPolytope::fromBox(makeBox(Vec3(1e4, 2e4, 3e3), Vec3(1e4 + 0.5, 2e4 + 0.25, 3e3 + 2)))
                  .volume(),
              0.25, 1e-10);
}

TEST(HPolytope, VolumeOfChamferedBox) {
  // [0, a] x [0, b] x [0, c]; edge chamfer cuts a right triangle with legs d from the edge
  // x = a, y = b (prism d^2 / 2 * c), corner chamfer cuts a tetrahedron with legs e at 0.
  const double a = 2.0;
  const double b = 3.0;
  const double c = 1.5;
  const double d = 0.5;
  const double e = 0.75;
  HPolytope p = HPolytope::fromBox(makeBox(Vec3::Zero(), Vec3(a, b, c)));
  p.addHalfspace(Vec3(1, 1, 0), a + b - d);
  p.addHalfspace(Vec3(-1, -1, -1), -e);
  EXPECT_NEAR(p.volume(), a * b * c - d * d / 2 * c - e * e * e / 6, 1e-13);
  // Duplicate and touching rows change nothing.
  p.addHalfspace(Vec3(2, 2, 0), 2 * (a + b - d));
  p.addHalfspace(Vec3(1, 1, 1), a + b + c);
  EXPECT_NEAR(p.volume(), a * b * c - d * d / 2 * c - e * e * e / 6, 1e-13);
}

TEST(HPolytope, VolumeIsAdditiveAndMatchesBruteForce) {
  std::mt19937 rng(99);
  std::normal_distribution<double> gauss;
  for (int trial = 0; trial < 200; ++trial) {
    const HPolytope p = randomChamferedBox(rng, Vec3(100.5, -50.25, 10.0), trial % 13);
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    const double volume = p.volume();
    EXPECT_NEAR(volume, test::bruteForceVolume(p, bruteForceVertices(p)), 1e-9);
    // Split by a random plane through the Chebyshev centre.
    const Vec3 n(gauss(rng), gauss(rng), gauss(rng));
    const double offset = n.dot(p.chebyshevCentre().centre);
    HPolytope below = p;
    below.addHalfspace(n, offset);
    HPolytope above = p;
    above.addHalfspace(-n, -offset);
    EXPECT_GT(below.volume(), 0.0);
    EXPECT_GT(above.volume(), 0.0);
    EXPECT_NEAR(below.volume() + above.volume(), volume, 1e-11);
  }
}

TEST(HPolytope, VolumeOfFlatPolytopeIsZero) {
  HPolytope p = unitCube();
  p.addHalfspace(Vec3(1, 0, 0), 0.0);  // x <= 0 and x >= 0
  EXPECT_NEAR(p.volume(), 0.0, 1e-15);
  EXPECT_EQ(p.vertices().size(), 4u);
}

// ---- intersectsBoxInterior ----

TEST(HPolytope, IntersectsBoxInteriorBoxes) {
  const HPolytope cube = unitCube();
  EXPECT_TRUE(cube.intersectsBoxInterior(makeBox(Vec3(0.5, 0.5, 0.5), Vec3(2, 2, 2))));
  EXPECT_TRUE(cube.intersectsBoxInterior(makeBox(Vec3(-1, -1, -1), Vec3(2, 2, 2))));  // inside
  EXPECT_TRUE(cube.intersectsBoxInterior(makeBox(Vec3(0.2, 0.2, 0.2), Vec3(0.3, 0.3, 0.3))));
  // Shared face, edge, corner, disjoint.
  EXPECT_FALSE(cube.intersectsBoxInterior(makeBox(Vec3(1, 0, 0), Vec3(2, 1, 1))));
  EXPECT_FALSE(cube.intersectsBoxInterior(makeBox(Vec3(1, 1, 0), Vec3(2, 2, 1))));
  EXPECT_FALSE(cube.intersectsBoxInterior(makeBox(Vec3(1, 1, 1), Vec3(2, 2, 2))));
  EXPECT_FALSE(cube.intersectsBoxInterior(makeBox(Vec3(1.5, 0, 0), Vec3(2, 1, 1))));
  // Overlaps below / above the tolerance.
  EXPECT_FALSE(cube.intersectsBoxInterior(makeBox(Vec3(1 - 1e-10, 0, 0), Vec3(2, 1, 1))));
  EXPECT_TRUE(cube.intersectsBoxInterior(makeBox(Vec3(1 - 1e-6, 0, 0), Vec3(2, 1, 1))));
  EXPECT_FALSE(cube.intersectsBoxInterior(makeBox(Vec3(1 - 1e-6, 0, 0), Vec3(2, 1, 1)), 1e-6));
  // Degenerate (flat) box.
  EXPECT_FALSE(cube.intersectsBoxInterior(makeBox(Vec3(0.5, 0, 0), Vec3(0.5, 1, 1))));
}

TEST(HPolytope, IntersectsBoxInteriorChamferThroughBoxCornerOrEdge) {
  const AlignedBox box = makeBox(Vec3::Zero(), Vec3::Ones());
  const AlignedBox big = makeBox(Vec3::Constant(-5), Vec3::Constant(5));
  HPolytope corner = HPolytope::fromBox(big);
  corner.addHalfspace(Vec3(1, 1, 1), 0.0);  // touches box only at (0, 0, 0)
  EXPECT_FALSE(corner.intersectsBoxInterior(box));
  HPolytope edge = HPolytope::fromBox(big);
  edge.addHalfspace(Vec3(1, 1, 0), 0.0);  // touches box only along x = y = 0
  EXPECT_FALSE(edge.intersectsBoxInterior(box));
  HPolytope farEdge = HPolytope::fromBox(big);
  farEdge.addHalfspace(Vec3(-1, -1, 0), -2.0);  // x + y >= 2: touches the edge x = y = 1
  EXPECT_FALSE(farEdge.intersectsBoxInterior(box));
  // Slightly deeper planes do intersect.
  HPolytope deeper = HPolytope::fromBox(big);
  deeper.addHalfspace(Vec3(1, 1, 1), 1e-6);
  EXPECT_TRUE(deeper.intersectsBoxInterior(box));
  HPolytope deeperEdge = HPolytope::fromBox(big);
  deeperEdge.addHalfspace(Vec3(-1, -1, 0), -2.0 + 1e-6);
  EXPECT_TRUE(deeperEdge.intersectsBoxInterior(box));
}

TEST(HPolytope, IntersectsBoxInteriorFarFromOrigin) {
  const Vec3 o(8192.0, -4096.0, 2048.0);
  HPolytope p = HPolytope::fromBox(makeBox(o, o + Vec3(1, 1, 1)));
  p.addHalfspace(Vec3(1, 1, 0), o.x() + o.y() + 1.0);  // cuts the cube diagonally
  // The neighbour box beyond the diagonal only touches the chamfer's edge at (o + (1, 0, *)).
  EXPECT_FALSE(p.intersectsBoxInterior(makeBox(o + Vec3(1, 0, 0), o + Vec3(2, 1, 1))));
  EXPECT_FALSE(p.intersectsBoxInterior(makeBox(o + Vec3(0.5, 0.5, 0), o + Vec3(1, 1, 1))));
  EXPECT_TRUE(p.intersectsBoxInterior(makeBox(o + Vec3(0.4, 0.4, 0), o + Vec3(1, 1, 1))));
}

TEST(HPolytope, IntersectsBoxInteriorMatchesChebyshevOfIntersection) {
  std::mt19937 rng(555);
  std::uniform_real_distribution<double> coord(-0.5, 3.5);
  int positives = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const HPolytope p = randomChamferedBox(rng, Vec3::Zero(), trial % 13);
    Vec3 lo(coord(rng), coord(rng), coord(rng));
    Vec3 hi(coord(rng), coord(rng), coord(rng));
    const Vec3 l = lo.cwiseMin(hi);
    const Vec3 h = lo.cwiseMax(hi);
    const AlignedBox box = makeBox(l, h);
    const double radius = stacked(p, HPolytope::fromBox(box)).chebyshevCentre().radius_m;
    if (std::abs(radius) < 1e-6) continue;  // too close to call for a randomised test
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    EXPECT_EQ(p.intersectsBoxInterior(box), radius > 0.0);
    EXPECT_NEAR(radius, bruteForceRadius(stacked(p, HPolytope::fromBox(box))), 1e-10);
    positives += radius > 0.0 ? 1 : 0;
  }
  EXPECT_GT(positives, 50);
}

// ---- intersects ----

TEST(HPolytope, IntersectsOverlappingBoxesGivesLargestBall) {
  const HPolytope a = HPolytope::fromBox(makeBox(Vec3::Zero(), Vec3(2, 2, 2)));
  const HPolytope b = HPolytope::fromBox(makeBox(Vec3(1, 0.5, -1), Vec3(4, 4, 4)));
  const auto w = a.intersects(b);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->radius_m, 0.5, 1e-12);  // overlap [1, 2] x [0.5, 2] x [0, 2]
  EXPECT_NEAR(w->point.x(), 1.5, 1e-12);
  EXPECT_TRUE(ballInside(a, w->point, w->radius_m, 1e-12));
  EXPECT_TRUE(ballInside(b, w->point, w->radius_m, 1e-12));
}

TEST(HPolytope, IntersectsTouchingOrDisjointGivesNothing) {
  const HPolytope a = unitCube();
  EXPECT_FALSE(a.intersects(HPolytope::fromBox(makeBox(Vec3(1, 0, 0), Vec3(2, 1, 1)))));
  EXPECT_FALSE(a.intersects(HPolytope::fromBox(makeBox(Vec3(1, 1, 1), Vec3(2, 2, 2)))));
  EXPECT_FALSE(a.intersects(HPolytope::fromBox(makeBox(Vec3(3, 0, 0), Vec3(4, 1, 1)))));
  // Two halves of a cube sharing the chamfer plane x + y = 1.
  HPolytope lower = unitCube();
  lower.addHalfspace(Vec3(1, 1, 0), 1.0);
  HPolytope upper = unitCube();
  upper.addHalfspace(Vec3(-1, -1, 0), -1.0);
  EXPECT_FALSE(lower.intersects(upper));
  EXPECT_FALSE(upper.intersects(lower));
  // Shift the plane of one by 1e-6: now they overlap in a thin slab.
  HPolytope upperShifted = unitCube();
  upperShifted.addHalfspace(Vec3(-1, -1, 0), -1.0 + 1e-6);
  const auto w = lower.intersects(upperShifted);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->radius_m, 0.5e-6 / std::sqrt(2.0), 1e-12);
}

TEST(HPolytope, IntersectsWitnessLiesInsideBoth) {
  std::mt19937 rng(8080);
  std::uniform_real_distribution<double> shift(-2.0, 2.0);
  int found = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 base = trial % 2 == 0 ? Vec3::Zero() : Vec3(2048.5, 1024.25, -512.0);
    const HPolytope a = randomChamferedBox(rng, base, trial % 9);
    const HPolytope b =
        randomChamferedBox(rng, base + Vec3(shift(rng), shift(rng), shift(rng)), trial % 7);
    const double radius = stacked(a, b).chebyshevCentre().radius_m;
    const auto w = a.intersects(b);
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    if (std::abs(radius) < 1e-6) continue;
    ASSERT_EQ(w.has_value(), radius > 0.0);
    if (!w) continue;
    ++found;
    EXPECT_NEAR(w->radius_m, radius, 1e-9);
    EXPECT_TRUE(ballInside(a, w->point, w->radius_m, 1e-9));
    EXPECT_TRUE(ballInside(b, w->point, w->radius_m, 1e-9));
    // Symmetric.
    const auto v = b.intersects(a);
    ASSERT_TRUE(v.has_value());
    EXPECT_NEAR(v->radius_m, w->radius_m, 1e-9);
  }
  EXPECT_GT(found, 50);
}

TEST(HPolytope, IntersectsUnboundedHalfspaces) {
  HPolytope a;
  a.addHalfspace(Vec3(1, 0, 0), 1.0);
  HPolytope b;
  b.addHalfspace(Vec3(0, 1, 0), 1.0);
  const auto w = a.intersects(b);
  ASSERT_TRUE(w.has_value());
  EXPECT_GE(w->radius_m, 1e6);
  EXPECT_TRUE(ballInside(a, w->point, w->radius_m, 1e-3));
  HPolytope c;
  c.addHalfspace(Vec3(-1, 0, 0), -1.0);  // x >= 1: touches a
  EXPECT_FALSE(a.intersects(c));
}

TEST(HPolytope, IntersectsRespectsTheTolerance) {
  // Overlap slab of thickness 0.02: the largest ball has radius 0.01.
  const HPolytope a = unitCube();
  const HPolytope b = HPolytope::fromBox(makeBox(Vec3(0.98, 0, 0), Vec3(2, 1, 1)));
  ASSERT_TRUE(a.intersects(b, 0.009).has_value());
  EXPECT_NEAR(a.intersects(b, 0.009)->radius_m, 0.01, 1e-12);
  EXPECT_FALSE(a.intersects(b, 0.011).has_value());
  EXPECT_TRUE(a.intersectsBoxInterior(makeBox(Vec3(0.98, 0, 0), Vec3(2, 1, 1)), 0.009));
  EXPECT_FALSE(a.intersectsBoxInterior(makeBox(Vec3(0.98, 0, 0), Vec3(2, 1, 1)), 0.011));
}

// ---- touches ----

TEST(HPolytope, TouchesBoxesSideBySideAtTheLargestDisc) {
  const HPolytope a = unitCube();
  // [1, 3] x [0.5, 3] x [0, 1]: the shared face is [0.5, 1] x [0, 1] on x = 1, largest disc 0.25.
  const HPolytope b = HPolytope::fromBox(makeBox(Vec3(1, 0.5, 0), Vec3(3, 3, 1)));
  const auto w = a.touches(b);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->radius_m, 0.25, 1e-9);
  EXPECT_NEAR(w->point.x(), 1.0, 1e-12);
  EXPECT_NEAR(w->point.y(), 0.75, 1e-9);
  EXPECT_TRUE(a.contains(w->point));
  EXPECT_TRUE(b.contains(w->point));
  const auto v = b.touches(a);
  ASSERT_TRUE(v.has_value());
  EXPECT_NEAR(v->radius_m, 0.25, 1e-9);
}

TEST(HPolytope, TouchesNeedsAPatchOfPositiveArea) {
  const HPolytope a = unitCube();
  // An edge, a corner, a gap, and a face patch thinner than the tolerance.
  EXPECT_FALSE(a.touches(HPolytope::fromBox(makeBox(Vec3(1, 1, 0), Vec3(2, 2, 1)))));
  EXPECT_FALSE(a.touches(HPolytope::fromBox(makeBox(Vec3(1, 1, 1), Vec3(2, 2, 2)))));
  EXPECT_FALSE(a.touches(HPolytope::fromBox(makeBox(Vec3(1.5, 0, 0), Vec3(2, 1, 1)))));
  EXPECT_FALSE(a.touches(HPolytope::fromBox(makeBox(Vec3(1, 1 - 1e-10, 0), Vec3(2, 2, 1)))));
  const HPolytope thin = HPolytope::fromBox(makeBox(Vec3(1, 0.98, 0), Vec3(2, 2, 1)));
  EXPECT_TRUE(a.touches(thin, 0.009).has_value());
  EXPECT_FALSE(a.touches(thin, 0.011).has_value());
  // The radius asked for does not loosen the plane: a gap of 0.05 is a gap with 0.1 too.
  EXPECT_FALSE(a.touches(HPolytope::fromBox(makeBox(Vec3(1.05, 0, 0), Vec3(2, 1, 1))), 0.1));
  // A face of b whose rows leave x = 1 empty: b lies beyond a chamfer that cuts the plane off.
  HPolytope cut = HPolytope::fromBox(makeBox(Vec3(1, 0, 0), Vec3(2, 1, 1)));
  cut.addHalfspace(Vec3(-1, 0, 0), -1.5);
  EXPECT_FALSE(a.touches(cut));
}

TEST(HPolytope, TouchesFindsTheLargestDiscWhenTheBoundsCentreIsCutOff) {
  // On x = 1, the patch is the triangle y + z <= 0.5, y, z >= 0 of b's chamfer: the centre of
  // its bounds lies outside it, and the LP finds the inscribed disc, radius 0.5 / (2 + sqrt 2).
  const HPolytope a = unitCube();
  HPolytope b = HPolytope::fromBox(makeBox(Vec3(1, 0, 0), Vec3(2, 1, 1)));
  b.addHalfspace(Vec3(0, 1, 1), 0.5);
  const auto w = a.touches(b);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->radius_m, 0.5 / (2.0 + std::sqrt(2.0)), 1e-9);
  EXPECT_NEAR(w->point.x(), 1.0, 1e-12);
  EXPECT_TRUE(a.contains(w->point));
  EXPECT_TRUE(b.contains(w->point));
}

TEST(HPolytope, TouchesWithoutAxisRowsAlongThePlane) {
  // Neither polytope has a y row: chamfers bound y on the plane x = 1 (0 <= y <= 1 for both),
  // so the patch has no axis bounds along y and the disc comes from the LP, finite.
  HPolytope a;  // 0 <= x <= 1, 0 <= z <= 1, x - 1 <= y <= 2 - x
  a.addHalfspace(Vec3(1, 0, 0), 1.0);
  a.addHalfspace(Vec3(-1, 0, 0), 0.0);
  a.addHalfspace(Vec3(0, 0, 1), 1.0);
  a.addHalfspace(Vec3(0, 0, -1), 0.0);
  a.addHalfspace(Vec3(1, 1, 0), 2.0);
  a.addHalfspace(Vec3(1, -1, 0), 1.0);
  HPolytope b;  // 1 <= x <= 2, 0 <= z <= 1, 1 - x <= y <= x
  b.addHalfspace(Vec3(-1, 0, 0), -1.0);
  b.addHalfspace(Vec3(1, 0, 0), 2.0);
  b.addHalfspace(Vec3(0, 0, 1), 1.0);
  b.addHalfspace(Vec3(0, 0, -1), 0.0);
  b.addHalfspace(Vec3(-1, 1, 0), 0.0);
  b.addHalfspace(Vec3(-1, -1, 0), -1.0);
  const auto w = a.touches(b);
  ASSERT_TRUE(w.has_value());
  EXPECT_TRUE(w->point.allFinite());
  EXPECT_NEAR(w->radius_m, 0.5, 1e-9);
  EXPECT_NEAR(w->point.x(), 1.0, 1e-12);
  EXPECT_TRUE(a.contains(w->point));
  EXPECT_TRUE(b.contains(w->point));
}

TEST(HPolytope, TouchesAlongAChamferPlane) {
  // Two halves of a cube sharing the plane x + y = 1: a rectangle of sqrt(2) x 1.
  HPolytope lower = unitCube();
  lower.addHalfspace(Vec3(1, 1, 0), 1.0);
  HPolytope upper = unitCube();
  upper.addHalfspace(Vec3(-1, -1, 0), -1.0);
  const auto w = lower.touches(upper);
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(w->radius_m, 0.5, 1e-9);
  EXPECT_NEAR(w->point.x() + w->point.y(), 1.0, 1e-12);
  EXPECT_NEAR(w->point.z(), 0.5, 1e-9);
  EXPECT_TRUE(lower.contains(w->point));
  EXPECT_TRUE(upper.contains(w->point));
  // Far from the origin, the same.
  const Vec3 far(2048.5, 1024.25, -512.0);
  HPolytope lower_far = HPolytope::fromBox(makeBox(far, far + Vec3(1, 1, 1)));
  lower_far.addHalfspace(Vec3(1, 1, 0), 1.0 + far.x() + far.y());
  HPolytope upper_far = HPolytope::fromBox(makeBox(far, far + Vec3(1, 1, 1)));
  upper_far.addHalfspace(Vec3(-1, -1, 0), -1.0 - far.x() - far.y());
  const auto f = lower_far.touches(upper_far);
  ASSERT_TRUE(f.has_value());
  EXPECT_NEAR(f->radius_m, 0.5, 1e-9);
  EXPECT_TRUE(lower_far.contains(f->point));
  EXPECT_TRUE(upper_far.contains(f->point));
}

TEST(HPolytope, IntersectsManyRowsUseTheHeapPath) {
  // Two 90-row polytopes circumscribing unit spheres 1.5 apart: the largest common ball has
  // radius between 0.25 (the lens) and 1.
  std::mt19937 rng(77);
  std::normal_distribution<double> gauss;
  HPolytope a;
  HPolytope b;
  const Vec3 shift(1.5, 0, 0);
  for (int i = 0; i < 90; ++i) {
    const Vec3 n = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    a.addHalfspace(n, 1.0);
    b.addHalfspace(n, 1.0 + n.dot(shift));
  }
  const auto w = a.intersects(b);
  ASSERT_TRUE(w.has_value());
  EXPECT_GT(w->radius_m, 0.25);
  EXPECT_LT(w->radius_m, 1.0);
  EXPECT_TRUE(ballInside(a, w->point, w->radius_m, 1e-9));
  EXPECT_TRUE(ballInside(b, w->point, w->radius_m, 1e-9));
  EXPECT_NEAR(w->radius_m, stacked(a, b).chebyshevCentre().radius_m, 1e-12);
}

TEST(HPolytope, ResultsAreDeterministic) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const HPolytope p = randomChamferedBox(rng, Vec3::Zero(), 10);
    EXPECT_EQ(p.vertices(), p.vertices());
    EXPECT_EQ(p.volume(), p.volume());
    EXPECT_EQ(p.chebyshevCentre().centre, p.chebyshevCentre().centre);
    EXPECT_EQ(p.removeRedundant().b(), p.removeRedundant().b());
  }
}

}  // namespace
}  // namespace voxroad
