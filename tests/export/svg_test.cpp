// SVG export: polytope cross-sections of known polytopes, and the written slice of a hand-built
// roadmap (polygon coordinates, occupied voxel runs, path, viewBox, error paths).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <regex>
#include <sstream>

#include "export/export_test_util.hpp"
#include "export/slice_layout.hpp"
#include "test_util.hpp"
#include "voxroad/export/svg.hpp"

namespace voxroad {
namespace {

using Point2 = Eigen::Vector2d;

// True if `got` is `want` up to a cyclic shift (same orientation), to tol.
bool sameCycle(const std::vector<Point2>& got, const std::vector<Point2>& want, double tol) {
  if (got.size() != want.size()) return false;
  for (std::size_t shift = 0; shift < got.size(); ++shift) {
    bool all = true;
    for (std::size_t i = 0; i < got.size() && all; ++i)
      all = (got[(i + shift) % got.size()] - want[i]).norm() <= tol;
    if (all) return true;
  }
  return false;
}

std::string show(const std::vector<Point2>& poly) {
  std::ostringstream out;
  for (const Point2& p : poly)
    out << "(" << p.x() << ", " << p.y() << ") ";
  return out.str();
}

std::vector<Point2> parsePoints(const std::string& text) {
  std::vector<Point2> out;
  std::istringstream in(text);
  for (std::string pair; in >> pair;) {
    const std::size_t comma = pair.find(',');
    out.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return out;
}

TEST(SvgExport, SliceOfABoxIsItsRectangleCounterClockwise) {
  const HPolytope box =
      HPolytope::fromBox({Eigen::Vector3d(0.5, 1, 0), Eigen::Vector3d(2.5, 3, 2)});
  const std::vector<Point2> poly = sliceAtHeight(box, 1.0);
  EXPECT_TRUE(sameCycle(poly, {{0.5, 1}, {2.5, 1}, {2.5, 3}, {0.5, 3}}, 1e-12)) << show(poly);
  EXPECT_TRUE(sliceAtHeight(box, 2.5).empty());
  EXPECT_TRUE(sliceAtHeight(box, -0.1).empty());
  EXPECT_TRUE(sameCycle(sliceAtHeight(box, 2.0), {{0.5, 1}, {2.5, 1}, {2.5, 3}, {0.5, 3}}, 1e-12));
}

TEST(SvgExport, SliceOfAChamferedSlantedBoxIsTheExpectedPentagon) {
  HPolytope p = HPolytope::fromBox({Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2)});
  p.addHalfspace(Eigen::Vector3d(1, 0, 1), 3.0);  // x + z <= 3: at z = 1.5, x <= 1.5
  p.addHalfspace(Eigen::Vector3d(1, 1, 0), 3.0);  // x + y <= 3
  const std::vector<Point2> poly = sliceAtHeight(p, 1.5);
  EXPECT_TRUE(sameCycle(poly, {{0, 0}, {1.5, 0}, {1.5, 1.5}, {1, 2}, {0, 2}}, 1e-12)) << show(poly);
  // Lower down the slanted row no longer cuts: x <= 2 and the chamfer give another pentagon.
  const std::vector<Point2> low = sliceAtHeight(p, 0.5);
  EXPECT_TRUE(sameCycle(low, {{0, 0}, {2, 0}, {2, 1}, {1, 2}, {0, 2}}, 1e-12)) << show(low);
  // The top edge x + z = 3 meets z = 2 at x = 1: the slice there is the rectangle [0,1] x [0,2].
  const std::vector<Point2> top = sliceAtHeight(p, 2.0);
  EXPECT_TRUE(sameCycle(top, {{0, 0}, {1, 0}, {1, 2}, {0, 2}}, 1e-12)) << show(top);
}

TEST(SvgExport, WritesFlippedPolygonsVoxelRunsPathAndViewBox) {
  const Roadmap rm = test::handBuiltSliceRoadmap();
  SvgOptions options;
  options.z_m = 0.5;
  options.path_m = {Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(3.5, 1.5, 0.5)};
  const std::string path = (test::tempDir() / "slice.svg").string();
  writeSvg(rm, path, options);
  const std::string svg = test::readBytes(path);

  const std::regex polygon(
      "<polygon id=\"(region_[0-9]+)\" fill=\"(#[0-9a-f]{6})\"[^>]* points=\"([^\"]*)\"");
  std::vector<std::pair<std::string, std::vector<Point2>>> polygons;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), polygon);
       it != std::sregex_iterator(); ++it)
    polygons.emplace_back((*it)[1], parsePoints((*it)[3]));
  ASSERT_EQ(polygons.size(), 2U);
  EXPECT_EQ(polygons[0].first, "region_00000");
  // y is flipped: SVG y = -world y, so a counter-clockwise world polygon appears clockwise.
  EXPECT_TRUE(sameCycle(polygons[0].second, {{0, 0}, {3, 0}, {3, -3}, {0, -3}}, 1e-12))
      << show(polygons[0].second);
  EXPECT_TRUE(sameCycle(polygons[1].second, {{2, -1}, {4, -1}, {4, -2}, {2, -2}}, 1e-12))
      << show(polygons[1].second);

  const std::size_t group = svg.find("<g id=\"occupied\"");
  ASSERT_NE(group, std::string::npos);
  const std::string occupied = svg.substr(group, svg.find("</g>", group) - group);
  const std::regex rect(
      "<rect x=\"([^\"]+)\" y=\"([^\"]+)\" width=\"([^\"]+)\" height=\"([^\"]+)\"/>");
  std::vector<std::array<double, 4>> rects;
  for (auto it = std::sregex_iterator(occupied.begin(), occupied.end(), rect);
       it != std::sregex_iterator(); ++it)
    rects.push_back(
        {std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]), std::stod((*it)[4])});
  ASSERT_EQ(rects.size(), 2U);  // layer 0 only; the two voxels of row 3 merged into one run
  EXPECT_EQ(rects[0], (std::array<double, 4>{3, -1, 1, 1}));
  EXPECT_EQ(rects[1], (std::array<double, 4>{0, -4, 2, 1}));

  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(svg, m, std::regex("<polyline id=\"path\"[^>]* points=\"([^\"]*)\"")));
  EXPECT_TRUE(sameCycle(parsePoints(m[1]), {{0.5, -0.5}, {3.5, -1.5}}, 0.0));
  ASSERT_TRUE(std::regex_search(svg, m, std::regex("viewBox=\"([^\"]+)\"")));
  std::istringstream box(m[1]);
  double x0 = 0, y0 = 0, w = 0, h = 0;
  box >> x0 >> y0 >> w >> h;
  EXPECT_LT(x0, 0.0);
  EXPECT_LT(y0, -4.0);  // top of the map is world y = 4
  EXPECT_GT(x0 + w, 4.0);
  EXPECT_GT(y0 + h, 0.0);
  EXPECT_NE(svg.find("<g id=\"scale_bar\">"), std::string::npos);
}

// The regions along a path: exact on the two boxes (a point, a segment in one, one that
// touches a face, one in none), and on a built roadmap every region holding a sample of a
// random segment is reported.
TEST(SvgExport, RegionsAlongAPathAreThoseItMeets) {
  const Roadmap rm = test::handBuiltSliceRoadmap();
  using P = std::vector<Eigen::Vector3d>;
  EXPECT_EQ(regionsAlongPath(rm, P{{3.5, 1.5, 1.5}}), (std::vector<int>{1}));
  EXPECT_EQ(regionsAlongPath(rm, P{{0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}}), (std::vector<int>{0}));
  EXPECT_EQ(regionsAlongPath(rm, P{{0.5, 0.5, 0.5}, {1.5, 0.5, 0.5}, {3.5, 1.5, 1.5}}),
            (std::vector<int>{0, 1}));
  EXPECT_EQ(regionsAlongPath(rm, P{{4.0, 1.5, 0.0}, {4.0, 1.5, 2.0}}), (std::vector<int>{1}));
  EXPECT_TRUE(regionsAlongPath(rm, P{{3.5, 3.5, 0.5}, {3.9, 3.9, 1.5}}).empty());
  EXPECT_TRUE(regionsAlongPath(rm, P{}).empty());

  const Roadmap& built = test::smallExportRoadmap();
  std::mt19937_64 rng(7);
  const Vec3 lo = built.frame().cornerM();
  const Vec3 size = built.frame().maxCornerM() - lo;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 a = lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(size);
    const Vec3 b = lo + Vec3(u(rng), u(rng), u(rng)).cwiseProduct(size);
    const std::vector<int> along = regionsAlongPath(built, {a, b});
    for (std::size_t r = 0; r < built.regions().size(); ++r) {
      bool sampled = false;
      for (int k = 0; k <= 200 && !sampled; ++k)
        sampled = built.regions()[r].polytope.contains(a + (k / 200.0) * (b - a), 0.0);
      if (sampled) {
        EXPECT_TRUE(std::binary_search(along.begin(), along.end(), static_cast<int>(r)))
            << "trial " << trial << ", region " << r;
      }
    }
  }
}

// With path_regions_only only the regions along the path are drawn; the start and the goal get
// their discs.
TEST(SvgExport, PathRegionsOnlyAndEndMarkers) {
  const Roadmap rm = test::handBuiltSliceRoadmap();
  SvgOptions options;
  options.z_m = 0.5;
  options.path_m = {Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(1.5, 2.5, 0.5)};
  options.path_regions_only = true;
  const std::string path = (test::tempDir() / "only.svg").string();
  writeSvg(rm, path, options);
  const std::string svg = test::readBytes(path);
  EXPECT_NE(svg.find("<polygon id=\"region_00000\""), std::string::npos);
  EXPECT_EQ(svg.find("<polygon id=\"region_00001\""), std::string::npos);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      svg, m,
      std::regex("<circle id=\"start\" cx=\"([^\"]+)\" cy=\"([^\"]+)\"[^>]* fill=\"#1a9850\"")));
  EXPECT_EQ(std::stod(m[1]), 0.5);
  EXPECT_EQ(std::stod(m[2]), -0.5);
  ASSERT_TRUE(std::regex_search(
      svg, m,
      std::regex("<circle id=\"goal\" cx=\"([^\"]+)\" cy=\"([^\"]+)\"[^>]* fill=\"#d73027\"")));
  EXPECT_EQ(std::stod(m[1]), 1.5);
  EXPECT_EQ(std::stod(m[2]), -2.5);
  options.path_regions_only = false;
  writeSvg(rm, path, options);
  EXPECT_NE(test::readBytes(path).find("<polygon id=\"region_00001\""), std::string::npos);
  options.path_regions_only = true;
  options.path_m.clear();
  test::expectInputErrorWith([&] { writeSvg(rm, path, options); },
                             "svg path_regions_only is set without a path");
}

TEST(SvgExport, UpperLayerShowsItsOwnVoxelsAndOnlyTheRegionsItCuts) {
  const Roadmap rm = test::handBuiltSliceRoadmap();
  SvgOptions options;
  options.z_m = 1.5;
  const std::string path = (test::tempDir() / "upper.svg").string();
  writeSvg(rm, path, options);
  const std::string svg = test::readBytes(path);
  EXPECT_EQ(svg.find("region_00000"), std::string::npos);
  EXPECT_NE(svg.find("<polygon id=\"region_00001\""), std::string::npos);
  EXPECT_NE(svg.find("<rect x=\"2.0\" y=\"-3.0\" width=\"1.0\" height=\"1.0\"/>"),
            std::string::npos)
      << svg;
}

TEST(SvgExport, SliceOfABuiltRoadmapCoversTheFreeVoxelCentresOfItsLayer) {
  const Roadmap& rm = test::smallExportRoadmap();
  const double z_m = rm.frame().cornerM().z() + 2.5 * rm.frame().resolutionM();
  std::vector<std::vector<Point2>> slices;
  for (const Region& r : rm.regions())
    slices.push_back(sliceAtHeight(r.polytope, z_m));
  const OccupancyGrid grid = rm.occupancyGrid();
  for (int y = 0; y < grid.ny(); ++y) {
    for (int x = 0; x < grid.nx(); ++x) {
      const Voxel v{x, y, 2};
      if (!grid.isFree(v)) continue;
      const Vec3 c = grid.centreOf(v);
      bool covered = false;
      for (std::size_t r = 0; r < rm.regions().size() && !covered; ++r) {
        if (!rm.regions()[r].polytope.contains(c)) continue;
        // Then the slice polygon must contain the centre too (counter-clockwise half-planes).
        const auto& poly = slices[r];
        ASSERT_GE(poly.size(), 3U);
        bool inside = true;
        for (std::size_t k = 0; k < poly.size(); ++k) {
          const Point2 e = poly[(k + 1) % poly.size()] - poly[k];
          const Point2 d = c.head<2>() - poly[k];
          inside = inside && e.x() * d.y() - e.y() * d.x() >= -1e-9;
        }
        covered = inside;
        EXPECT_TRUE(inside) << "voxel centre in region " << r << " but outside its slice";
      }
    }
  }
}

TEST(SvgExport, BadOptionsAndUnwritablePathsThrow) {
  const Roadmap rm = test::handBuiltSliceRoadmap();
  const auto dir = test::tempDir();
  SvgOptions above;
  above.z_m = 2.5;
  try {
    writeSvg(rm, (dir / "a.svg").string(), above);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2.5"), std::string::npos) << e.what();
  }
  SvgOptions opacity;
  opacity.fill_opacity = 1.5;
  EXPECT_THROW(writeSvg(rm, (dir / "b.svg").string(), opacity), InputError);
  const std::string bad = (dir / "missing" / "c.svg").string();
  try {
    writeSvg(rm, bad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace voxroad
