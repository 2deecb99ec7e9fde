// HTML export in a real browser: exports pages of the small test roadmap, screenshots them with
// headless Chromium (software WebGL through SwiftShader) and checks, by decoding the PNG with
// libpng, that the regions were drawn in their palette colours. Skips when no chromium is
// installed (Debian: apt-get install chromium; setup.sh group 'browser'). Chromium is looked
// up as $VOXROAD_CHROMIUM, else chromium / chromium-browser / google-chrome on PATH.
// Registered as its own test (label 'browser') at the end of tests/CMakeLists.txt.
#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "export/export_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/html.hpp"

namespace voxroad {
namespace {

namespace fs = std::filesystem;

// The chromium executable, or "" when none is found.
std::string findChromium() {
  if (const char* env = std::getenv("VOXROAD_CHROMIUM"); env != nullptr && *env != '\0')
    return fs::exists(env) ? std::string(env) : std::string();
  const char* path_env = std::getenv("PATH");
  std::istringstream dirs(path_env != nullptr ? path_env : "");
  std::vector<std::string> folders;
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty()) folders.push_back(dir);
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    for (const std::string& dir : folders) {
      const fs::path candidate = fs::path(dir) / name;
      std::error_code ec;
      if (fs::is_regular_file(candidate, ec)) return candidate.string();
    }
  }
  return {};
}

// An RGB image.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major, 3 bytes per pixel
};

// Decodes a PNG file to 8-bit RGB (alpha composited onto white). Fails the test on error.
Image readPng(const fs::path& file) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  Image image;
  if (png_image_begin_read_from_file(&png, file.c_str()) == 0) {
    ADD_FAILURE() << "cannot read " << file << ": " << png.message;
    return image;
  }
  png.format = PNG_FORMAT_RGB;
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  image.rgb.resize(PNG_IMAGE_SIZE(png));
  const png_color white{255, 255, 255};
  if (png_image_finish_read(&png, &white, image.rgb.data(), 0, nullptr) == 0) {
    ADD_FAILURE() << "cannot decode " << file << ": " << png.message;
    image = {};
  }
  png_image_free(&png);
  return image;
}

// Screenshots `page` with headless chromium at 800 x 600 into `png`; returns the exit status.
int screenshot(const std::string& chromium, const fs::path& page, const fs::path& png,
               const fs::path& work) {
  const fs::path profile = work / "profile";
  fs::remove_all(profile);
  fs::create_directories(profile);
  const std::string command =
      "timeout 120 '" + chromium +
      "' --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --use-angle=swiftshader --enable-unsafe-swiftshader --hide-scrollbars"
      " --user-data-dir='" +
      profile.string() + "' --screenshot='" + png.string() +
      "' --window-size=800,600 --virtual-time-budget=5000 'file://" + page.string() + "' > '" +
      (work / "chromium.log").string() + "' 2>&1";
  return std::system(command.c_str());
}

// Pixels within `tol` (per channel) of each colour.
std::vector<int> countNear(const Image& image, const std::vector<Rgb>& colours, int tol) {
  std::vector<int> counts(colours.size(), 0);
  for (std::size_t p = 0; p + 2 < image.rgb.size(); p += 3) {
    for (std::size_t c = 0; c < colours.size(); ++c) {
      if (std::abs(image.rgb[p] - colours[c].r) <= tol &&
          std::abs(image.rgb[p + 1] - colours[c].g) <= tol &&
          std::abs(image.rgb[p + 2] - colours[c].b) <= tol) {
        ++counts[c];
        break;
      }
    }
  }
  return counts;
}

class HtmlBrowser : public ::testing::Test {
 protected:
  void SetUp() override {
    chromium_ = findChromium();
    if (chromium_.empty())
      GTEST_SKIP() << "chromium not found (apt-get install chromium, or set VOXROAD_CHROMIUM)";
  }
  std::string chromium_;
};

TEST_F(HtmlBrowser, OpaqueRegionsShowTheirPaletteColours) {
  const Roadmap& rm = test::smallExportRoadmap();
  ASSERT_GE(rm.regions().size(), 2U);
  const fs::path work = test::tempDir();
  HtmlOptions options;
  options.region_opacity = 1.0;  // unlit and opaque: pixels are exactly the palette colours
  options.region_edges = false;
  options.show_voxels = false;
  writeHtml(rm, (work / "map.html").string(), options);
  ASSERT_EQ(screenshot(chromium_, work / "map.html", work / "shot.png", work), 0)
      << test::readBytes(work / "chromium.log");
  const Image image = readPng(work / "shot.png");
  ASSERT_EQ(image.width, 800);
  ASSERT_EQ(image.height, 600);

  std::vector<Rgb> palette;
  for (std::size_t r = 0; r < rm.regions().size(); ++r)
    palette.push_back(regionColour(static_cast<int>(r)));
  const std::vector<int> counts = countNear(image, palette, 3);
  int seen = 0, total = 0;
  for (int c : counts) {
    seen += c >= 200 ? 1 : 0;
    total += c;
  }
  EXPECT_GE(seen, 2) << "regions drawn in at least two palette colours (pixels per colour: "
                     << ::testing::PrintToString(counts) << ")\n"
                     << test::readBytes(work / "chromium.log");
  EXPECT_GE(total, 20000) << "the regions cover a good part of the view";
}

// The path is drawn over opaque regions that enclose it, with its start and goal markers; with
// only the path's regions shown fewer region pixels remain.
TEST_F(HtmlBrowser, PathAndEndsShowOverOpaqueRegions) {
  const Roadmap& rm = test::smallExportRoadmap();
  const fs::path work = test::tempDir();
  HtmlOptions options;
  options.region_opacity = 1.0;
  options.region_edges = false;
  options.show_voxels = false;
  options.path_m = {{1.1, -1.9, 0.6}, {2.0, -1.0, 1.0}, {3.5, 0.25, 1.5}};
  const std::vector<Rgb> marks = {{0x11, 0x11, 0x11}, {0x1a, 0x98, 0x50}, {0xd7, 0x30, 0x27}};
  std::vector<Rgb> palette;
  for (std::size_t r = 0; r < rm.regions().size(); ++r)
    palette.push_back(regionColour(static_cast<int>(r)));
  const auto shoot = [&](const std::string& name) {
    writeHtml(rm, (work / (name + ".html")).string(), options);
    EXPECT_EQ(screenshot(chromium_, work / (name + ".html"), work / (name + ".png"), work), 0)
        << test::readBytes(work / "chromium.log");
    return readPng(work / (name + ".png"));
  };
  const Image all = shoot("all");
  const std::vector<int> seen = countNear(all, marks, 3);
  EXPECT_GE(seen[0], 200) << "path pixels " << ::testing::PrintToString(seen);
  EXPECT_GE(seen[1], 20) << "start marker pixels " << ::testing::PrintToString(seen);
  EXPECT_GE(seen[2], 20) << "goal marker pixels " << ::testing::PrintToString(seen);
  options.path_regions_only = true;
  const Image only = shoot("only");
  // The regions off the path: some seen on the first page, none on the second.
  const std::vector<int> along = regionsAlongPath(rm, options.path_m);
  const std::vector<int> in_all = countNear(all, palette, 3);
  const std::vector<int> in_only = countNear(only, palette, 3);
  int off_seen = 0;
  for (std::size_t r = 0; r < palette.size(); ++r) {
    if (std::binary_search(along.begin(), along.end(), static_cast<int>(r))) continue;
    off_seen += in_all[r] >= 200 ? 1 : 0;
    EXPECT_LT(in_only[r], 50) << "region " << r << " is off the path";
  }
  EXPECT_GE(off_seen, 1) << ::testing::PrintToString(in_all);
  EXPECT_GE(countNear(only, marks, 3)[0], 200);
}

TEST_F(HtmlBrowser, DefaultPageDrawsTranslucentRegionsAndVoxels) {
  const Roadmap& rm = test::smallExportRoadmap();
  const fs::path work = test::tempDir();
  HtmlOptions options;
  options.path_m = {{1.1, -1.9, 0.6}, {2.0, -1.0, 1.0}, {3.5, 0.25, 1.5}};
  writeHtml(rm, (work / "map.html").string(), options);
  ASSERT_EQ(screenshot(chromium_, work / "map.html", work / "shot.png", work), 0)
      << test::readBytes(work / "chromium.log");
  const Image image = readPng(work / "shot.png");
  ASSERT_EQ(image.width, 800);
  // Coloured pixels (channels spread by > 40) below the info panel: the translucent regions.
  int coloured = 0;
  for (std::size_t p = 3 * 800 * 200; p + 2 < image.rgb.size(); p += 3) {
    const int hi = std::max({image.rgb[p], image.rgb[p + 1], image.rgb[p + 2]});
    const int lo = std::min({image.rgb[p], image.rgb[p + 1], image.rgb[p + 2]});
    coloured += hi - lo > 40 ? 1 : 0;
  }
  EXPECT_GE(coloured, 10000) << test::readBytes(work / "chromium.log");
}

}  // namespace
}  // namespace voxroad
