#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "geometry/brute_force.hpp"
#include "geometry/lp.hpp"
#include "voxroad/geometry/hpolytope.hpp"

namespace voxroad {
namespace {

using lp::Status;
using test::bruteForceLp;

Eigen::MatrixXd rowsOf(std::initializer_list<std::initializer_list<double>> rows) {
  const auto m = static_cast<Eigen::Index>(rows.size());
  const auto d = static_cast<Eigen::Index>(rows.begin()->size());
  Eigen::MatrixXd A(m, d);
  Eigen::Index i = 0;
  for (const auto& r : rows) {
    Eigen::Index k = 0;
    for (double v : r)
      A(i, k++) = v;
    ++i;
  }
  return A;
}

Eigen::VectorXd vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double x : values)
    v[i++] = x;
  return v;
}

/// max over rows of (a_i . x - b_i) / |a_i|.
double maxViolation(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, const Eigen::VectorXd& x) {
  double worst = -std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < A.rows(); ++i) {
    worst = std::max(worst, (A.row(i).dot(x) - b[i]) / A.row(i).norm());
  }
  return worst;
}

/// Checks an lp::maximise result against the brute-force vertex enumeration.
void expectMatchesBruteForce(const Eigen::MatrixXd& A, const Eigen::VectorXd& b,
                             const Eigen::VectorXd& c, double tol) {
  const lp::Result r = lp::maximise(A, b, c);
  const test::BruteLp ref = bruteForceLp(A, b, c);
  const auto d = c.size();
  if (!ref.feasible) {
    EXPECT_EQ(r.status, Status::kInfeasible) << "A=\n" << A << "\nb=" << b.transpose();
    return;
  }
  ASSERT_EQ(r.status, Status::kOptimal) << "A=\n"
                                        << A << "\nb=" << b.transpose() << "\nc=" << c.transpose();
  EXPECT_NEAR(r.value, ref.value, tol * std::max(1.0, std::abs(ref.value)));
  const Eigen::VectorXd x = r.x.head(d);
  EXPECT_NEAR(c.dot(x), r.value, 1e-12 * std::max(1.0, std::abs(r.value)));
  EXPECT_LE(maxViolation(A, b, x), tol * std::max(1.0, x.cwiseAbs().maxCoeff()));
  EXPECT_TRUE((r.x.tail(4 - d).array() == 0.0).all());
}

/// Random rows plus the box |x_k| <= 5 (shuffled in), so the optimum is a vertex.
void randomBoxedProblem(std::mt19937& rng, int d, Eigen::MatrixXd& A, Eigen::VectorXd& b,
                        Eigen::VectorXd& c) {
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> offset(-1.0, 2.0);
  const int extra = std::uniform_int_distribution<int>(0, 10)(rng);
  const int m = extra + 2 * d;
  A.setZero(m, d);
  b.setZero(m);
  for (int i = 0; i < extra; ++i) {
    for (int k = 0; k < d; ++k)
      A(i, k) = gauss(rng);
    b[i] = offset(rng);
  }
  for (int k = 0; k < d; ++k) {
    A(extra + 2 * k, k) = 1.0;
    A(extra + 2 * k + 1, k) = -1.0;
    b[extra + 2 * k] = 5.0;
    b[extra + 2 * k + 1] = 5.0;
  }
  std::vector<int> order(static_cast<std::size_t>(m));
  for (int i = 0; i < m; ++i)
    order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  const Eigen::MatrixXd A0 = A;
  const Eigen::VectorXd b0 = b;
  for (int i = 0; i < m; ++i) {
    A.row(i) = A0.row(order[i]);
    b[i] = b0[order[i]];
  }
  c.resize(d);
  for (int k = 0; k < d; ++k)
    c[k] = gauss(rng);
}

TEST(Lp, OneDimensionalInterval) {
  const lp::Result up = lp::maximise(rowsOf({{1}, {-1}}), vec({2, 3}), vec({1}));
  ASSERT_EQ(up.status, Status::kOptimal);
  EXPECT_DOUBLE_EQ(up.value, 2.0);
  EXPECT_DOUBLE_EQ(up.x[0], 2.0);
  const lp::Result down = lp::maximise(rowsOf({{1}, {-1}}), vec({2, 3}), vec({-2}));
  ASSERT_EQ(down.status, Status::kOptimal);
  EXPECT_DOUBLE_EQ(down.x[0], -3.0);
  EXPECT_DOUBLE_EQ(down.value, 6.0);
}

TEST(Lp, SquareCornerIn2D) {
  const lp::Result r = lp::maximise(rowsOf({{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}}),
                                    vec({1, 1, 1, 1, 1.5}), vec({1, 2}));
  ASSERT_EQ(r.status, Status::kOptimal);
  EXPECT_NEAR(r.x[0], 0.5, 1e-12);
  EXPECT_NEAR(r.x[1], 1.0, 1e-12);
  EXPECT_NEAR(r.value, 2.5, 1e-12);
}

TEST(Lp, RandomBoxedProblemsMatchBruteForce) {
  std::mt19937 rng(12345);
  for (int d = 1; d <= 4; ++d) {
    int infeasible = 0;
    for (int trial = 0; trial < 400; ++trial) {
      Eigen::MatrixXd A;
      Eigen::VectorXd b;
      Eigen::VectorXd c;
      randomBoxedProblem(rng, d, A, b, c);
      SCOPED_TRACE(testing::Message() << "d=" << d << " trial=" << trial);
      expectMatchesBruteForce(A, b, c, 1e-9);
      infeasible += bruteForceLp(A, b, c).feasible ? 0 : 1;
    }
    // The generator must exercise both outcomes.
    EXPECT_GT(infeasible, 10) << "d=" << d;
    EXPECT_LT(infeasible, 390) << "d=" << d;
  }
}

TEST(Lp, HighlyDegenerateIntegerProblemsMatchBruteForce) {
  // Coefficients in {-1, 0, 1} and offsets in {0, 1}: many rows through each vertex and many
  // zero-step pivots, the situation where a simplex without anti-cycling loops forever.
  std::mt19937 rng(777);
  std::uniform_int_distribution<int> coefficient(-1, 1);
  std::uniform_int_distribution<int> offset(0, 1);
  for (int d = 2; d <= 4; ++d) {
    for (int trial = 0; trial < 300; ++trial) {
      const int extra = std::uniform_int_distribution<int>(3, 14)(rng);
      Eigen::MatrixXd A(extra + 2 * d, d);
      Eigen::VectorXd b(extra + 2 * d);
      for (int i = 0; i < extra; ++i) {
        do {
          for (int k = 0; k < d; ++k)
            A(i, k) = coefficient(rng);
        } while (A.row(i).isZero());
        b[i] = offset(rng);
      }
      for (int k = 0; k < d; ++k) {
        A.row(extra + 2 * k).setZero();
        A.row(extra + 2 * k + 1).setZero();
        A(extra + 2 * k, k) = 1.0;
        A(extra + 2 * k + 1, k) = -1.0;
        b[extra + 2 * k] = 2.0;
        b[extra + 2 * k + 1] = 2.0;
      }
      Eigen::VectorXd c(d);
      for (int k = 0; k < d; ++k)
        c[k] = coefficient(rng);
      SCOPED_TRACE(testing::Message() << "d=" << d << " trial=" << trial);
      expectMatchesBruteForce(A, b, c, 1e-9);
    }
  }
}

TEST(Lp, ManyRowsThroughOneVertex) {
  // 30 rows through v whose normals surround c: the optimum is v, reached through a highly
  // degenerate vertex.
  std::mt19937 rng(99);
  std::normal_distribution<double> gauss;
  for (int d = 2; d <= 4; ++d) {
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::VectorXd v(d);
      Eigen::VectorXd c(d);
      for (int k = 0; k < d; ++k) {
        v[k] = gauss(rng);
        c[k] = gauss(rng);
      }
      const int m = 30;
      Eigen::MatrixXd A(m, d);
      Eigen::VectorXd b(m);
      for (int i = 0; i < m; ++i) {
        Eigen::VectorXd n = c.normalized();
        for (int k = 0; k < d; ++k)
          n[k] += 0.8 * gauss(rng);
        A.row(i) = n.transpose();
        b[i] = n.dot(v);
      }
      const lp::Result r = lp::maximise(A, b, c);
      ASSERT_EQ(r.status, Status::kOptimal);
      EXPECT_NEAR(r.value, c.dot(v), 1e-9 * std::max(1.0, std::abs(c.dot(v))));
      EXPECT_LE(maxViolation(A, b, r.x.head(d)), 1e-9);
    }
  }
}

TEST(Lp, DuplicateAndScaledRowsDoNotChangeTheResult) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> scale(1e-3, 1e6);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::MatrixXd A;
    Eigen::VectorXd b;
    Eigen::VectorXd c;
    randomBoxedProblem(rng, 3, A, b, c);
    const lp::Result plain = lp::maximise(A, b, c);
    // Every row three times, each copy scaled by a random positive factor.
    Eigen::MatrixXd A3(3 * A.rows(), 3);
    Eigen::VectorXd b3(3 * A.rows());
    for (Eigen::Index i = 0; i < A.rows(); ++i) {
      for (int copy = 0; copy < 3; ++copy) {
        const double s = scale(rng);
        A3.row(3 * i + copy) = s * A.row(i);
        b3[3 * i + copy] = s * b[i];
      }
    }
    const lp::Result tripled = lp::maximise(A3, b3, c);
    ASSERT_EQ(tripled.status, plain.status);
    if (plain.status == Status::kOptimal) {
      EXPECT_NEAR(tripled.value, plain.value, 1e-9 * std::max(1.0, std::abs(plain.value)));
    }
  }
}

// Captured from a path-refinement subproblem (two polytopes sharing faces plus Kelley cuts):
// rows 0 and 7 (and 1 and 10) are the same plane up to rounding. Before duplicate rows were
// filtered, the kernel swapped 0 and 7 forever, each violated by rounding while the other was
// active. Columns: a_x a_y a_z a_t b.
TEST(Lp, RoundingDuplicatesOfActiveRowsDoNotCycle) {
  const std::vector<std::array<double, 5>> rows = {
      {0.70710678118654757, 0, -0.70710678118654757, 0, 3.9523939676655579e-14},
      {0, -1, 0, 0, 7.4033844047697386},
      {0, 1, 0, 0, 3.5966155952302614},
      {-1, 0, 0, 0, 0},
      {0, 0, 1, 0, 4.9999999999999432},
      {0, -0.70710678118654757, 0.70710678118654757, 0, 8.7705172222761139},
      {-0.316227766016838, -0.94868329805051388, 0, 0, 6.3910116018190175},
      {0.70710678118654757, 0, -0.70710678118654757, 0, 3.9523939676655579e-14},
      {-0.316227766016838, 0, 0.94868329805051388, 0, 6.0083275543198491},
      {0, 0.70710678118654757, 0.70710678118654757, 0, 1.8360844955220161},
      {0, -1, 0, 0, 7.4033844047697386},
      {0, 1, 0, 0, 5.5966155952302614},
      {-1, 0, 0, 0, 4},
      {0, 0, 1, 0, 6.9999999999999432},
      {0, 0, 0, -1, -5.5117511301275188},
      {0.00023102056032375939, 0.0029321294982008438, 0.00023102056041535238, -0.9999956479283334,
       -5.5117298389463967},
      {0.051662851526619077, -0.87909285644011115, 0.051662851526619077, -0.47101767408478801,
       -0.54278476609039172},
      {-0.26079088475633611, -0.73929826726072401, -0.26079088475633611, -0.56339533267618191,
       -2.5619246128512083},
      {0.025810306018315916, -0.75342038606662975, 0.025810306018315916, -0.6565252303344421,
       -2.6760968988800466},
      {-0.10759355370094416, -0.61051664975429998, -0.10759355370094416, -0.77724942893307392,
       -4.0516400636662837},
      {-0.002965124267966975, -0.51829915537294602, -0.002965124267966975, -0.85518910283974137,
       -4.3567639275245487},
      {-0.044234586569614973, -0.37885119391237843, -0.044234586569614973, -0.92334087723505232,
       -5.0111494583282683},
      {-0.010791505081907115, -0.29362635174574786, -0.010791505081907115, -0.95579843711768886,
       -5.1593641768819882},
      {-0.019221626278670346, -0.20329984105960103, -0.019221626278649484, -0.97873910353655946,
       -5.3720755680968288},
      {-0.0085461632376506134, -0.15220954247422958, -0.0085461632376506134, -0.98827434519348745,
       -5.4173958223480003},
      {-0.0089020019042575817, -0.10370310171449781, -0.0089020019041733348, -0.99452861970834572,
       -5.4754965484780351},
      {-0.0051582808907199313, -0.076786312780573657, -0.0051582808907714032, -0.99702088566191438,
       -5.4875166775659672},
      {-0.0042906662746634797, -0.052139339357760044, -0.0042906662746213502, -0.99862138453829219,
       -5.5025230606827265},
      {-0.0028136565271342788, -0.038467099158764, -0.0028136565270816937, -0.99925194468472511,
       -5.5055932597763082},
      {-0.0021095564267682673, -0.026111178428897458, -0.0021095564267263156, -0.99965459329931516,
       -5.5094066828752482},
      {-0.0014675928111839954, -0.019239291080666722, -0.0014675928094257313, -0.99981275348007026,
       -5.5101853995408847},
      {-0.0010467105150122815, -0.013061999967981868, -0.0010467105122925811, -0.99991359274241165,
       -5.5111511437371936},
      {-0.00074936051061066976, -0.0096194220906533345, -0.00074936051055693746,
       -0.99995317072165546, -5.5113495503070435},
      {-0.00052150266742367131, -0.0065320838378355017, -0.00052150266738192779,
       -0.99997839374192055, -5.5115948374851547},
      {-0.00037863741470167418, -0.0048094371863297335, -0.00037863741464749595,
       -0.99998829122213595, -5.5116461022721035},
      {-0.00028321599850275939, -0.0036096196809155515, -0.00028321599834954964,
       -0.99999340508983126, -5.5116808862132789},
      {-0.0002603178030634187, -0.0032662435980879852, -0.00026031780302167458,
       -0.99999459804642987, -5.5117090059180196},
      {-0.00017487079756599229, -0.0022070593938369144, -0.00017487079751547728,
       -0.99999753386157919, -5.5117272982720422},
      {0.0012504864647853388, 0.014863172449418538, 0.0012504864637432893, -0.99988797306095467,
       -5.5107002988246121},
      {0.00063010500556917343, 0.0077262340676619683, 0.00063010500565254858, -0.99996975516387265,
       -5.5114919091720793},
      {0.00033459574059259038, 0.004168517908641348, 0.00033459574064510344, -0.99999119973619066,
       -5.5116872587963002},
  };
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), 4);
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    A.row(k) << rows[i][0], rows[i][1], rows[i][2], rows[i][3];
    b[k] = rows[i][4];
  }
  const Eigen::Vector4d c(0, 0, 0, -1);
  const lp::Result r = lp::maximise(A, b, c);
  ASSERT_EQ(r.status, Status::kOptimal);
  EXPECT_LE((A * r.x.head<4>() - b).maxCoeff(), 1e-8);
  const test::BruteLp brute = bruteForceLp(A, b, c);
  ASSERT_TRUE(brute.feasible);
  EXPECT_NEAR(r.value, brute.value, 1e-8);
}

TEST(Lp, InfeasibleProblems) {
  EXPECT_EQ(lp::maximise(rowsOf({{1}, {-1}}), vec({-1, -1}), vec({1})).status, Status::kInfeasible);
  // Unit cube and x + y + z >= 3.5.
  EXPECT_EQ(
      lp::maximise(
          rowsOf(
              {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {-1, -1, -1}}),
          vec({1, 0, 1, 0, 1, 0, -3.5}), vec({0, 0, 1}))
          .status,
      Status::kInfeasible);
  // Two disjoint slabs in 4D, unbounded in the other directions.
  EXPECT_EQ(
      lp::maximise(rowsOf({{0, 0, 1, 0}, {0, 0, -1, 0}}), vec({-1, -1}), vec({1, 1, 1, 1})).status,
      Status::kInfeasible);
  // Barely infeasible: the gap (1e-6) is far above the tolerance.
  EXPECT_EQ(lp::maximise(rowsOf({{1, 1}, {-1, -1}}), vec({1, -1 - 1e-6}), vec({1, 0})).status,
            Status::kInfeasible);
}

TEST(Lp, UnboundedProblems) {
  // max x with y in [-1, 1]: unbounded, the returned point is feasible and far out along x.
  const lp::Result r = lp::maximise(rowsOf({{0, 1}, {0, -1}}), vec({1, 1}), vec({1, 0}));
  EXPECT_EQ(r.status, Status::kUnbounded);
  EXPECT_GT(r.x[0], 1e6);
  EXPECT_LE(std::abs(r.x[1]), 1.0 + 1e-9);
  // A 3D cone opening upwards.
  EXPECT_EQ(lp::maximise(rowsOf({{1, 0, -1}, {-1, 0, -1}, {0, 1, -1}, {0, -1, -1}}),
                         vec({0, 0, 0, 0}), vec({0.1, 0.2, 1}))
                .status,
            Status::kUnbounded);
  // No rows at all.
  EXPECT_EQ(lp::maximise(Eigen::MatrixXd(0, 3), Eigen::VectorXd(0), vec({0, 0, 1})).status,
            Status::kUnbounded);
}

TEST(Lp, BoundedObjectiveOnUnboundedSetIsOptimal) {
  // max y s.t. y <= 1 (x free) and max x + y s.t. x + y <= 2, x - y <= 100.
  const lp::Result a = lp::maximise(rowsOf({{0, 1}}), vec({1}), vec({0, 1}));
  ASSERT_EQ(a.status, Status::kOptimal);
  EXPECT_NEAR(a.value, 1.0, 1e-12);
  const lp::Result b = lp::maximise(rowsOf({{1, 1}, {1, -1}}), vec({2, 100}), vec({1, 1}));
  ASSERT_EQ(b.status, Status::kOptimal);
  EXPECT_NEAR(b.value, 2.0, 1e-6);
  EXPECT_LE(b.x[0] + b.x[1], 2.0 + 1e-6);
}

TEST(Lp, ZeroObjectiveReturnsAFeasiblePoint) {
  const Eigen::MatrixXd A = rowsOf({{1, 1, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}});
  const Eigen::VectorXd b = vec({1, -0.2, -0.2, -0.2});
  const lp::Result r = lp::maximise(A, b, vec({0, 0, 0}));
  ASSERT_EQ(r.status, Status::kOptimal);
  EXPECT_EQ(r.value, 0.0);
  EXPECT_LE(maxViolation(A, b, r.x.head(3)), 1e-12);
}

TEST(Lp, ZeroRows) {
  // 0 . x <= 1 holds everywhere; 0 . x <= -1 nowhere.
  const lp::Result ok = lp::maximise(rowsOf({{0, 0}, {1, 0}, {0, 1}}), vec({1, 2, 3}), vec({1, 1}));
  ASSERT_EQ(ok.status, Status::kOptimal);
  EXPECT_NEAR(ok.value, 5.0, 1e-12);
  EXPECT_EQ(lp::maximise(rowsOf({{0, 0}, {1, 0}, {0, 1}}), vec({-1, 2, 3}), vec({1, 1})).status,
            Status::kInfeasible);
}

TEST(Lp, FarFromTheOriginMatchesTranslatedProblem) {
  // The same problems shifted by t: the optimum moves by t and the value by c . t.
  std::mt19937 rng(31);
  const Eigen::Vector3d t(1.0e4, -3.0e3, 7.5e3);
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::MatrixXd A;
    Eigen::VectorXd b;
    Eigen::VectorXd c;
    randomBoxedProblem(rng, 3, A, b, c);
    const lp::Result near = lp::maximise(A, b, c);
    const Eigen::VectorXd bFar = b + A * t;
    const lp::Result far = lp::maximise(A, bFar, c);
    ASSERT_EQ(far.status, near.status);
    if (near.status != Status::kOptimal) continue;
    EXPECT_NEAR(far.value, near.value + c.dot(t), 1e-7);
    EXPECT_LE(maxViolation(A, bFar, far.x.head(3)), 1e-8);
  }
}

TEST(Lp, IsDeterministic) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::MatrixXd A;
    Eigen::VectorXd b;
    Eigen::VectorXd c;
    randomBoxedProblem(rng, 4, A, b, c);
    const lp::Result first = lp::maximise(A, b, c);
    const lp::Result second = lp::maximise(A, b, c);
    EXPECT_EQ(first.status, second.status);
    EXPECT_EQ(first.value, second.value);
    EXPECT_TRUE((first.x.array() == second.x.array()).all());
  }
}

TEST(Lp, ManyRowsUseTheHeapPathCorrectly) {
  // 300 tangent planes of the unit sphere in 3D: max c . x is close to |c|.
  std::mt19937 rng(2024);
  std::normal_distribution<double> gauss;
  Eigen::MatrixXd A(300, 3);
  for (int i = 0; i < 300; ++i)
    A.row(i) = Eigen::RowVector3d(gauss(rng), gauss(rng), gauss(rng));
  const Eigen::VectorXd b = A.rowwise().norm();
  const Eigen::VectorXd c = vec({0.3, -0.4, 1.2});
  const lp::Result r = lp::maximise(A, b, c);
  ASSERT_EQ(r.status, Status::kOptimal);
  EXPECT_GE(r.value, c.norm() - 1e-12);
  EXPECT_LE(r.value, 1.5 * c.norm());
  EXPECT_LE(maxViolation(A, b, r.x.head(3)), 1e-12);
}

}  // namespace
}  // namespace voxroad
