#include "voxroad/geometry/lattice_volume.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <random>
#include <vector>

#include "geometry/brute_force.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

using Vec3 = Eigen::Vector3d;

// Cells whose centre lies in at least one polytope, by testing every cell centre.
std::int64_t bruteForceCells(const std::vector<HPolytope>& polytopes, const AlignedBox& clip,
                             double cell_m) {
  std::int64_t n[3];
  for (int a = 0; a < 3; ++a)
    n[a] = static_cast<std::int64_t>(std::floor((clip.hi[a] - clip.lo[a]) / cell_m + 1e-9));
  std::int64_t count = 0;
  for (std::int64_t k = 0; k < n[2]; ++k)
    for (std::int64_t j = 0; j < n[1]; ++j)
      for (std::int64_t i = 0; i < n[0]; ++i) {
        const Vec3 c = clip.lo + cell_m * Vec3(i + 0.5, j + 0.5, k + 0.5);
        for (const HPolytope& p : polytopes) {
          if (p.contains(c, kGeometryTolerance)) {
            ++count;
            break;
          }
        }
      }
  return count;
}

// The union volume of `polytopes` on the lattice equals the brute-force cell count (and is
// found at all), on one thread and on each of `threads`.
void expectBruteForceVolume(const std::vector<HPolytope>& polytopes, const AlignedBox& clip,
                            double cell, int trial, std::initializer_list<int> threads) {
  std::vector<const HPolytope*> pointers;
  for (const HPolytope& p : polytopes)
    pointers.push_back(&p);
  const double volume = unionVolumeOnLattice(pointers, clip, cell);
  const std::int64_t cells = bruteForceCells(polytopes, clip, cell);
  EXPECT_GT(cells, 0);
  EXPECT_NEAR(volume, static_cast<double>(cells) * cell * cell * cell, 1e-9) << trial;
  for (const int t : threads) {
    EXPECT_EQ(unionVolumeOnLattice(pointers, clip, cell, t), volume)
        << trial << ", " << t << " threads";
  }
}

TEST(LatticeVolume, UnionMatchesBruteForceCellCount) {
  // Overlapping chamfered boxes, some reaching out of the clip box; the lattice rows (97 cells)
  // are not a multiple of 64, so runs of set cells start, end and cross inside words.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> where(-0.5, 3.5);
  const AlignedBox clip{Vec3::Zero(), Vec3(4.85, 2.5, 2.0)};
  const double cell = 0.05;
  for (int trial = 0; trial < 4; ++trial) {
    std::vector<HPolytope> polytopes;
    for (int i = 0; i < 6; ++i)
      polytopes.push_back(
          test::randomChamferedBox(rng, Vec3(where(rng), where(rng) - 1.0, 0.0), 3));
    // Slabs of layers per thread: 40 layers in 3 and 7 uneven slabs, and more threads than
    // layers.
    expectBruteForceVolume(polytopes, clip, cell, trial, {3, 7, 64});
  }
}

// A box cut by `cuts` random vertical planes (no z coefficient): the extruded floor plans'
// regions, whose lattice rows take the path that finds a row's interval once for all layers.
HPolytope randomPrism(std::mt19937& rng, const Vec3& offset, int cuts) {
  std::uniform_real_distribution<double> extent(0.25, 3.0), unit(-1.0, 1.0), depth(0.05, 0.6);
  AlignedBox box{offset, offset + Vec3(extent(rng), extent(rng), extent(rng))};
  const HPolytope cube = HPolytope::fromBox(box);
  HPolytope::Matrix A(cube.rows() + cuts, 3);
  Eigen::VectorXd b(cube.rows() + cuts);
  A.topRows(cube.rows()) = cube.A();
  b.head(cube.rows()) = cube.b();
  for (int c = 0; c < cuts; ++c) {
    const Vec3 n(unit(rng), unit(rng), 0.0);
    double support = 0.0;
    for (int k = 0; k < 2; ++k)
      support += n[k] * (n[k] > 0 ? box.hi[k] : box.lo[k]);
    A.row(cube.rows() + c) = n.transpose();
    b[cube.rows() + c] = support - depth(rng) * n.head<2>().norm();
  }
  return HPolytope(A, b);
}

TEST(LatticeVolume, PrismsAndChamferedBoxesMatchBruteForce) {
  // Prisms (some cut off at or beyond the clip box's z faces) mixed with boxes chamfered in z.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> where(-0.5, 3.5), low(-0.6, 0.4);
  const AlignedBox clip{Vec3::Zero(), Vec3(4.85, 2.5, 2.0)};
  const double cell = 0.05;
  for (int trial = 0; trial < 6; ++trial) {
    std::vector<HPolytope> polytopes;
    for (int i = 0; i < 5; ++i)
      polytopes.push_back(randomPrism(rng, Vec3(where(rng), where(rng) - 1.0, low(rng)), i % 3));
    if (trial % 2 == 1) {
      polytopes.push_back(test::randomChamferedBox(rng, Vec3(where(rng), 0.0, 0.0), 3));
    }
    expectBruteForceVolume(polytopes, clip, cell, trial, {3});
  }
}

TEST(LatticeVolume, BoxFillingWholeWordsAndErrors) {
  // A box covering exactly 128 cells per row: whole words, no partial ones.
  const AlignedBox clip{Vec3::Zero(), Vec3(6.4, 0.2, 0.1)};
  const HPolytope box = HPolytope::fromBox(clip);
  EXPECT_NEAR(unionVolumeOnLattice({&box}, clip, 0.05), 6.4 * 0.2 * 0.1, 1e-9);
  EXPECT_THROW(unionVolumeOnLattice({&box}, clip, 0.0), InputError);
  EXPECT_THROW(unionVolumeOnLattice({&box}, clip, 0.05, 0), InputError);
  EXPECT_DOUBLE_EQ(unionVolumeOnLattice({}, clip, 0.05), 0.0);
}

}  // namespace
}  // namespace voxroad
