// Robot-body inflation against a brute force written from the contract in world coordinates:
// a free voxel must become occupied exactly when the body, placed at some point of its closed
// box, has an interior point in common with an occupied voxel box or leaves the map.
#include "voxroad/grid/robot_body.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "test_util.hpp"
#include "voxroad/decomp/region.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

constexpr double kTol = kBodyToleranceM;

OccupancyGrid randomGrid(std::mt19937& rng, int nx, int ny, int nz, unsigned percent, double res) {
  OccupancyGrid g(nx, ny, nz, res, Vec3(1.0, -2.0, 0.5));
  for (std::size_t i = 0; i < g.size(); ++i)
    g.set(i, rng() % 100 < percent ? kOccupied : kFree);
  return g;
}

// Gap between two closed intervals along one axis (0 when they meet).
double gap(double lo_a, double hi_a, double lo_b, double hi_b) {
  return std::max({0.0, lo_b - hi_a, lo_a - hi_b});
}

// Would the body, placed somewhere in box `a`, overlap the interior of obstacle box `o`?
bool bodyMeets(const RobotBody& body, const AlignedBox& a, const AlignedBox& o) {
  double g[3];
  for (int k = 0; k < 3; ++k)
    g[k] = gap(a.lo[k], a.hi[k], o.lo[k], o.hi[k]);
  switch (body.shape) {
    case RobotShape::kPoint:
      return false;
    case RobotShape::kSphere:
      return std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]) < body.radius_m - kTol;
    case RobotShape::kBox:
      return g[0] < body.half_extents_m.x() - kTol && g[1] < body.half_extents_m.y() - kTol &&
             g[2] < body.half_extents_m.z() - kTol;
    case RobotShape::kCylinder: {
      // Reference z in [a.lo.z, a.hi.z], body z in [p_z, p_z + h]: some p_z < o.hi.z with
      // p_z + h > o.lo.z.
      const bool z_meets = a.lo.z() < o.hi.z() && o.lo.z() - a.hi.z() < body.height_m - kTol;
      return z_meets && std::hypot(g[0], g[1]) < body.radius_m - kTol;
    }
  }
  return false;
}

// Would the body, placed somewhere in box `a`, leave the map box?
bool bodyLeaves(const RobotBody& body, const AlignedBox& a, const AlignedBox& map) {
  Vec3 reach_lo = Vec3::Zero(), reach_hi = Vec3::Zero();
  switch (body.shape) {
    case RobotShape::kPoint:
      return false;
    case RobotShape::kSphere:
      reach_lo = reach_hi = Vec3::Constant(body.radius_m);
      break;
    case RobotShape::kBox:
      reach_lo = reach_hi = body.half_extents_m;
      break;
    case RobotShape::kCylinder:
      reach_lo = Vec3(body.radius_m, body.radius_m, 0.0);
      reach_hi = Vec3(body.radius_m, body.radius_m, body.height_m);
      break;
  }
  for (int k = 0; k < 3; ++k) {
    if (a.lo[k] - map.lo[k] < reach_lo[k] - kTol) return true;
    if (map.hi[k] - a.hi[k] < reach_hi[k] - kTol) return true;
  }
  return false;
}

// On a 2D map (one layer) the body is its footprint: would it, placed somewhere in cell `a`,
// overlap the interior of cell `o`'s square or leave the plan's rectangle?
bool footprintMeets(const RobotBody& body, const AlignedBox& a, const AlignedBox& o) {
  const double gx = gap(a.lo.x(), a.hi.x(), o.lo.x(), o.hi.x());
  const double gy = gap(a.lo.y(), a.hi.y(), o.lo.y(), o.hi.y());
  if (body.shape == RobotShape::kBox) {
    return gx < body.half_extents_m.x() - kTol && gy < body.half_extents_m.y() - kTol;
  }
  return std::hypot(gx, gy) < body.radius_m - kTol;  // the disc of a sphere or a cylinder
}

bool footprintLeaves(const RobotBody& body, const AlignedBox& a, const AlignedBox& map) {
  for (int k = 0; k < 2; ++k) {
    const double reach = body.shape == RobotShape::kBox ? body.half_extents_m[k] : body.radius_m;
    if (a.lo[k] - map.lo[k] < reach - kTol || map.hi[k] - a.hi[k] < reach - kTol) return true;
  }
  return false;
}

OccupancyGrid bruteInflate(const OccupancyGrid& g, const RobotBody& body) {
  OccupancyGrid out = g;
  const AlignedBox map{g.cornerM(), g.maxCornerM()};
  const bool planar = g.frame().isPlanar();
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (g.at(i) != kFree) continue;
    const AlignedBox a = voxelWorldBox(g, g.voxelOfIndex(i));
    bool blocked = planar ? footprintLeaves(body, a, map) : bodyLeaves(body, a, map);
    for (std::size_t j = 0; j < g.size() && !blocked; ++j) {
      const AlignedBox o = voxelWorldBox(g, g.voxelOfIndex(j));
      blocked = g.at(j) != kFree && (planar ? footprintMeets(body, a, o) : bodyMeets(body, a, o));
    }
    out.set(i, blocked ? kOccupied : kFree);
  }
  return out;
}

// planar: 2D maps of one layer (and larger, as they are cheaper), else 3D ones.
void expectMatchesBruteForce(const RobotBody& body, std::uint32_t seed, int trials, double res,
                             bool planar = false) {
  std::mt19937 rng(seed);
  for (int t = 0; t < trials; ++t) {
    const int side = planar ? 20 : 8;
    OccupancyGrid g =
        randomGrid(rng, 3 + static_cast<int>(rng() % side), 3 + static_cast<int>(rng() % side),
                   planar ? 1 : 3 + static_cast<int>(rng() % 8), 1 + rng() % 6, res);
    if (planar) g.markPlanar();
    const OccupancyGrid got = inflateForBody(g, body);
    ASSERT_EQ(got.dims(), g.dims());
    EXPECT_EQ(got.cornerM(), g.cornerM());
    EXPECT_EQ(got.cells(), bruteInflate(g, body).cells())
        << body.describe() << ", trial " << t << ", " << g.nx() << " x " << g.ny() << " x "
        << g.nz() << " voxels of " << res << " m";
    for (int threads : {2, 3})
      EXPECT_EQ(inflateForBody(g, body, threads).cells(), got.cells());
  }
}

// Radii below one voxel, exact multiples and in between, on two resolutions.
TEST(RobotBody, SphereMatchesBruteForce) {
  for (double res : {0.1, 0.3}) {
    for (double r : {0.05, 0.1, 0.15, 0.2, 0.3, 0.45, 0.6, 0.7}) {
      expectMatchesBruteForce(RobotBody::sphere(r), 11, 4, res);
    }
  }
}

TEST(RobotBody, BoxMatchesBruteForce) {
  for (double res : {0.1, 0.3}) {
    for (const Vec3& h : {Vec3(0.05, 0.05, 0.05), Vec3(0.3, 0.12, 0.07), Vec3(0.1, 0.45, 0.6)}) {
      expectMatchesBruteForce(RobotBody::box(h), 12, 4, res);
    }
  }
}

TEST(RobotBody, CylinderMatchesBruteForce) {
  for (double res : {0.1, 0.3}) {
    for (const auto& [r, h] :
         {std::pair{0.05, 0.2}, std::pair{0.15, 0.3}, std::pair{0.3, 0.7}, std::pair{0.25, 0.05}}) {
      expectMatchesBruteForce(RobotBody::cylinder(r, h), 13, 4, res);
    }
  }
}

// A 2D map: every body is its footprint on the floor, and the outside above and below the one
// layer does not count.
TEST(RobotBody, FootprintsOnA2DMapMatchBruteForce) {
  for (double res : {0.05, 0.3}) {
    for (double r : {0.02, 0.05, 0.15, 0.2, 0.45}) {
      expectMatchesBruteForce(RobotBody::sphere(r), 14, 4, res, true);
      expectMatchesBruteForce(RobotBody::cylinder(r, 1.5), 15, 4, res, true);
    }
    for (const Vec3& h : {Vec3(0.05, 0.05, 0.05), Vec3(0.3, 0.12, 2.0), Vec3(0.1, 0.45, 0.01)}) {
      expectMatchesBruteForce(RobotBody::box(h), 16, 4, res, true);
    }
  }
  OccupancyGrid plan(9, 9, 1, 0.1);
  // One layer alone is a 3D map: its floor and ceiling are the map's faces, and block it all.
  EXPECT_EQ(inflateForBody(plan, RobotBody::sphere(0.25)).countFree(), 0u);
  plan.markPlanar();
  const OccupancyGrid out = inflateForBody(plan, RobotBody::sphere(0.25));
  EXPECT_TRUE(out.frame().isPlanar());
  EXPECT_FALSE(out.isOccupied({4, 4, 0}));  // the layer's own floor and ceiling do not count
  EXPECT_TRUE(out.isOccupied({1, 4, 0}));   // 0.1 m from the plan's edge
  EXPECT_FALSE(out.isOccupied({3, 4, 0}));  // 0.3 m
  OccupancyGrid volume(3, 3, 2, 0.1);
  test::expectInputErrorWith([&] { volume.markPlanar(); },
                             "a 2D map has one layer, this one has 2");
}

// The bug this replaces: inflating by voxel centre distance left a 0.2 m sphere on a 0.3 m map
// with nothing inflated. Box distance blocks every voxel touching an obstacle, even at a corner.
TEST(RobotBody, RadiusBelowOneVoxelBlocksTouchingVoxels) {
  OccupancyGrid g(7, 7, 7, 0.3);
  g.set({3, 3, 3}, kOccupied);
  const OccupancyGrid out = inflateForBody(g, RobotBody::sphere(0.2));
  for (int z = 1; z < 6; ++z)
    for (int y = 1; y < 6; ++y)
      for (int x = 1; x < 6; ++x) {
        const int cheb = std::max({std::abs(x - 3), std::abs(y - 3), std::abs(z - 3)});
        EXPECT_EQ(out.isOccupied({x, y, z}), cheb <= 1) << x << " " << y << " " << z;
      }
  // The map boundary is an obstacle too: the outer layer is blocked.
  EXPECT_TRUE(out.isOccupied({0, 3, 3}));
  EXPECT_TRUE(out.isOccupied({6, 6, 6}));
}

// A gap of exactly the radius is enough (contact is allowed); the tolerance absorbs rounding.
TEST(RobotBody, ExactRadiusGapStaysFree) {
  OccupancyGrid g(9, 3, 3, 0.3);
  g.set({0, 1, 1}, kOccupied);
  const OccupancyGrid out = inflateForBody(g, RobotBody::box(Vec3(0.6, 0.1, 0.1)));
  EXPECT_TRUE(out.isOccupied({2, 1, 1}));   // gap 0.3 m < 0.6 m
  EXPECT_FALSE(out.isOccupied({3, 1, 1}));  // gap 0.6 m: contact only
  EXPECT_TRUE(out.isOccupied({7, 1, 1}));   // 0.3 m from the map's face
  OccupancyGrid wide(12, 12, 12, 0.3);
  const OccupancyGrid sphere = inflateForBody(wide, RobotBody::sphere(0.6));
  EXPECT_TRUE(sphere.isOccupied({1, 5, 5}));   // 0.3 m from the map's face
  EXPECT_FALSE(sphere.isOccupied({2, 5, 5}));  // 0.6 m: exactly the radius
}

TEST(RobotBody, CylinderStandsOnTheFloorAndKeepsItsHeightBelowTheCeiling) {
  OccupancyGrid g(9, 9, 14, 0.1);  // 1.4 m high
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 9; ++x)
      g.set({x, y, 0}, kOccupied);  // floor
  g.set({4, 4, 6}, kOccupied);      // a lamp, z in [0.6, 0.7]
  const OccupancyGrid out = inflateForBody(g, RobotBody::cylinder(0.05, 0.35));
  EXPECT_FALSE(out.isOccupied({2, 2, 1}));  // standing on the floor is fine
  EXPECT_FALSE(out.isOccupied({2, 2, 9}));  // top at most 1.0 + 0.35 m
  EXPECT_TRUE(out.isOccupied({2, 2, 10}));  // top up to 1.1 + 0.35 m: through the ceiling
  EXPECT_TRUE(out.isOccupied({4, 4, 2}));   // under the lamp: 0.3 m gap < 0.35 m height
  EXPECT_FALSE(out.isOccupied({4, 4, 1}));  // 0.4 m gap
  EXPECT_FALSE(out.isOccupied({4, 4, 7}));  // standing on the lamp
  EXPECT_TRUE(out.isOccupied({5, 5, 5}));   // diagonal neighbour of the lamp: the disc reaches it
  EXPECT_FALSE(out.isOccupied({6, 4, 5}));  // 0.1 m away in x, more than the radius
}

TEST(RobotBody, InvalidBodiesNameTheField) {
  test::expectInputErrorWith([] { RobotBody::sphere(-0.1); }, "RobotBody.radius_m: must be >= 0");
  test::expectInputErrorWith([] { RobotBody::box(Vec3(0.1, 0.0, 0.1)); },
                             "RobotBody.half_extents_m.y: must be > 0 and finite, got 0");
  test::expectInputErrorWith(
      [] { RobotBody::cylinder(0.2, std::numeric_limits<double>::infinity()); },
      "RobotBody.height_m: must be > 0 and finite, got inf");
  RobotBody mixed = RobotBody::sphere(0.2);
  mixed.height_m = 1.0;
  test::expectInputErrorWith([&] { mixed.validate(); },
                             "RobotBody.height_m: must be 0 for a sphere");
  const OccupancyGrid g(4, 4, 4, 0.1);
  test::expectInputErrorWith([&] { (void)inflateForBody(g, RobotBody::sphere(500.0)); },
                             "more than 4096 voxels");
  test::expectInputErrorWith([&] { (void)inflateForBody(g, RobotBody::sphere(0.1), 0); },
                             "threads must be >= 1, got 0");
  EXPECT_EQ(inflateForBody(g, RobotBody::point()).cells(), g.cells());
  EXPECT_EQ(RobotBody::sphere(0.0), RobotBody::point());
}

TEST(RobotBody, DescribeNamesShapeAndSize) {
  EXPECT_EQ(RobotBody::point().describe(), "point");
  EXPECT_EQ(RobotBody::sphere(0.2).describe(), "sphere, radius 0.2 m");
  EXPECT_EQ(RobotBody::box(Vec3(0.3, 0.2, 0.1)).describe(), "box, half-extents 0.3 x 0.2 x 0.1 m");
  EXPECT_EQ(RobotBody::cylinder(0.25, 1.2).describe(), "cylinder, radius 0.25 m, height 1.2 m");
}

}  // namespace
}  // namespace voxroad
