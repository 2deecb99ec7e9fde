// HTML export: the page is self-contained (no network references, the viewer embedded) and its
// embedded JSON holds the regions' meshes and colours, the exposed occupied voxels (capped) and
// the path; error paths. Rendering in a browser: html_browser_check.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>

#include "export/export_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/html.hpp"
#include "voxroad/export/mesh.hpp"

namespace voxroad {
namespace {

// The JSON of the page's <script id="voxroad-data"> element.
nlohmann::json pageData(const std::string& page) {
  const std::string open = "<script type=\"application/json\" id=\"voxroad-data\">";
  const std::size_t begin = page.find(open);
  EXPECT_NE(begin, std::string::npos);
  if (begin == std::string::npos) return {};
  const std::size_t end = page.find("</script>", begin);
  EXPECT_NE(end, std::string::npos);
  return nlohmann::json::parse(page.substr(begin + open.size(), end - begin - open.size()));
}

// Exposed occupied voxels (an occupied voxel with a free face neighbour in the map).
std::set<std::size_t> exposedVoxels(const Roadmap& rm) {
  const Vec3i d = rm.frame().dims();
  std::set<std::size_t> out;
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x) {
        const auto at = [&](int i, int j, int k) {
          if (i < 0 || j < 0 || k < 0 || i >= d.x() || j >= d.y() || k >= d.z()) return true;
          return rm.isOccupied(static_cast<std::size_t>(i + d.x() * (j + d.y() * k)));
        };
        if (!at(x, y, z)) continue;
        if (!at(x - 1, y, z) || !at(x + 1, y, z) || !at(x, y - 1, z) || !at(x, y + 1, z) ||
            !at(x, y, z - 1) || !at(x, y, z + 1))
          out.insert(static_cast<std::size_t>(x + d.x() * (y + d.y() * z)));
      }
  return out;
}

TEST(HtmlExport, PageIsSelfContainedAndEmbedsTheViewer) {
  ASSERT_TRUE(htmlViewerAvailable());
  const auto path = test::tempDir() / "map.html";
  writeHtml(test::smallExportRoadmap(), path.string());
  const std::string page = test::readBytes(path);
  EXPECT_EQ(page.rfind("<!DOCTYPE html>", 0), 0U);
  // Nothing is fetched: no external scripts, stylesheets, images or imports.
  EXPECT_FALSE(std::regex_search(page, std::regex(R"(<(script|img|iframe)[^>]*\ssrc=)")));
  EXPECT_EQ(page.find("<link"), std::string::npos);
  EXPECT_FALSE(std::regex_search(page, std::regex(R"(import\s*\(|\bimport\s+[\w{*])")));
  EXPECT_NE(page.find("Three.js Authors"), std::string::npos);  // the bundled licence
  EXPECT_NE(page.find("id=\"voxroad-view\""), std::string::npos);
  EXPECT_NE(page.find("id=\"voxroad-toggles\""), std::string::npos);
}

TEST(HtmlExport, DataHoldsRegionMeshesColoursVoxelsAndPath) {
  const Roadmap& rm = test::smallExportRoadmap();
  HtmlOptions options;
  options.path_m = {{1.1, -1.9, 0.6}, {2.0, -1.0, 1.0}, {3.5, 0.25, 1.5}};
  options.title = "small <map> & \"quotes\"";
  const auto path = test::tempDir() / "map.html";
  writeHtml(rm, path.string(), options);
  const std::string page = test::readBytes(path);
  EXPECT_NE(page.find("<title>small &lt;map&gt; &amp; &quot;quotes&quot;</title>"),
            std::string::npos);
  const nlohmann::json data = pageData(page);
  EXPECT_EQ(data["title"], options.title);
  EXPECT_EQ(data["map"]["dims"], (std::vector<int>{12, 10, 6}));
  EXPECT_DOUBLE_EQ(data["map"]["resolution"].get<double>(), 0.25);
  EXPECT_EQ(data["map"]["corner"], (std::vector<double>{1.0, -2.0, 0.5}));
  EXPECT_DOUBLE_EQ(data["style"]["region_opacity"].get<double>(), 0.35);
  EXPECT_TRUE(data["style"]["clip_z"].is_null());
  EXPECT_TRUE(data["style"]["region_edges"].get<bool>());

  ASSERT_EQ(data["regions"].size(), rm.regions().size());
  for (std::size_t r = 0; r < rm.regions().size(); ++r) {
    const nlohmann::json& region = data["regions"][r];
    const PolytopeMesh mesh = polytopeMesh(rm.regions()[r].polytope);
    EXPECT_EQ(region["id"], r);
    EXPECT_EQ(region["colour"], hexColour(regionColour(static_cast<int>(r))));
    ASSERT_EQ(region["vertices"].size(), 3 * mesh.vertices_m.size());
    ASSERT_EQ(region["triangles"].size(), 3 * mesh.triangles.size());
    for (std::size_t v = 0; v < mesh.vertices_m.size(); ++v)
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(region["vertices"][3 * v + a].get<double>(), mesh.vertices_m[v][a], 5e-5);
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
      for (int a = 0; a < 3; ++a)
        EXPECT_EQ(region["triangles"][3 * t + a], mesh.triangles[t][a]);
  }

  // Runs along x cover exactly the exposed occupied voxels.
  const std::set<std::size_t> want = exposedVoxels(rm);
  std::set<std::size_t> got;
  const std::vector<int> runs = data["voxels"]["runs"];
  ASSERT_EQ(runs.size() % 4, 0U);
  for (std::size_t r = 0; r < runs.size(); r += 4) {
    ASSERT_GE(runs[r + 3], 1);
    ASSERT_LE(runs[r] + runs[r + 3], 12);
    for (int x = runs[r]; x < runs[r] + runs[r + 3]; ++x)
      EXPECT_TRUE(
          got.insert(static_cast<std::size_t>(x + 12 * (runs[r + 1] + 10 * runs[r + 2]))).second);
  }
  EXPECT_EQ(got, want);
  EXPECT_EQ(data["voxels"]["exposed"], want.size());
  EXPECT_EQ(data["voxels"]["shown"], want.size());
  EXPECT_EQ(data["voxels"]["stride"], 1);

  const std::vector<double> path_m = data["path"];
  ASSERT_EQ(path_m.size(), 9U);
  for (std::size_t p = 0; p < 3; ++p)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(path_m[3 * p + a], options.path_m[p][a], 1e-12);
}

TEST(HtmlExport, BoxCapThinsTheVoxelsAndSaysSo) {
  const Roadmap& rm = test::smallExportRoadmap();
  const std::size_t exposed = exposedVoxels(rm).size();
  const auto path = test::tempDir() / "map.html";
  writeHtml(rm, path.string());
  const std::size_t boxes = pageData(test::readBytes(path))["voxels"]["boxes"];
  ASSERT_GT(boxes, 8U);
  HtmlOptions options;
  options.max_boxes = 4;
  writeHtml(rm, path.string(), options);
  const std::string page = test::readBytes(path);
  const nlohmann::json data = pageData(page);
  const std::size_t shown = data["voxels"]["shown"];
  EXPECT_LE(data["voxels"]["runs"].size(), 4U * 4U);
  EXPECT_GE(data["voxels"]["runs"].size(), 4U * 2U);
  EXPECT_LT(shown, exposed);
  EXPECT_EQ(data["voxels"]["exposed"], exposed);
  EXPECT_EQ(data["voxels"]["stride"], (boxes + 3) / 4);
  EXPECT_NE(page.find("showing " + std::to_string(shown) + " of " + std::to_string(exposed)),
            std::string::npos);

  options.show_voxels = false;
  writeHtml(rm, path.string(), options);
  EXPECT_TRUE(pageData(test::readBytes(path))["voxels"]["runs"].empty());
}

TEST(HtmlExport, StyleOptionsReachThePage) {
  HtmlOptions options;
  options.clip_z_m = 1.25;
  options.region_opacity = 0.5;
  options.region_edges = false;
  const auto path = test::tempDir() / "map.html";
  writeHtml(test::smallExportRoadmap(), path.string(), options);
  const nlohmann::json style = pageData(test::readBytes(path))["style"];
  EXPECT_DOUBLE_EQ(style["clip_z"].get<double>(), 1.25);
  EXPECT_DOUBLE_EQ(style["region_opacity"].get<double>(), 0.5);
  EXPECT_FALSE(style["region_edges"].get<bool>());
}

TEST(HtmlExport, PathRegionsAndEndColoursReachThePage) {
  const Roadmap& rm = test::smallExportRoadmap();
  HtmlOptions options;
  options.path_m = {{1.1, -1.9, 0.6}, {2.0, -1.0, 1.0}, {3.5, 0.25, 1.5}};
  const auto path = test::tempDir() / "along.html";
  writeHtml(rm, path.string(), options);
  nlohmann::json data = pageData(test::readBytes(path));
  const std::vector<int> along = regionsAlongPath(rm, options.path_m);
  EXPECT_FALSE(along.empty());
  EXPECT_LT(along.size(), rm.regions().size());
  EXPECT_EQ(data["path_regions"].get<std::vector<int>>(), along);
  EXPECT_FALSE(data["style"]["path_regions_only"].get<bool>());
  EXPECT_EQ(data["style"]["start_colour"], "#1a9850");
  EXPECT_EQ(data["style"]["goal_colour"], "#d73027");
  options.path_regions_only = true;
  writeHtml(rm, path.string(), options);
  data = pageData(test::readBytes(path));
  EXPECT_TRUE(data["style"]["path_regions_only"].get<bool>());
  writeHtml(rm, path.string(), HtmlOptions{});
  EXPECT_TRUE(pageData(test::readBytes(path))["path_regions"].empty());
}

TEST(HtmlExport, RejectsBadOptionsAndUnwritablePaths) {
  const Roadmap& rm = test::smallExportRoadmap();
  const std::string out = (test::tempDir() / "map.html").string();
  HtmlOptions options;
  options.region_opacity = 1.5;
  EXPECT_THROW(writeHtml(rm, out, options), InputError);
  options = {};
  options.max_boxes = 0;
  EXPECT_THROW(writeHtml(rm, out, options), InputError);
  options = {};
  options.path_m = {{0, 0, 0}, {std::nan(""), 0, 0}};
  EXPECT_THROW(writeHtml(rm, out, options), InputError);
  options = {};
  options.clip_z_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(writeHtml(rm, out, options), InputError);
  options = {};
  options.path_regions_only = true;
  test::expectInputErrorWith([&] { writeHtml(rm, out, options); },
                             "html path_regions_only is set without a path");
  try {
    writeHtml(rm, "/nonexistent-dir/map.html");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/map.html"), std::string::npos);
  }
}

}  // namespace
}  // namespace voxroad
