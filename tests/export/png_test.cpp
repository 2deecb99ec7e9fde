// PNG export: the image of a hand-built roadmap decoded with libpng (size, occupied voxels,
// blended region fills, outlines, path, scale bar, layers), error paths of writePng and of the
// PNG encoder writePngRgba.
#include <gtest/gtest.h>
#include <png.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "export/export_test_util.hpp"
#include "test_util.hpp"
#include "voxroad/export/common.hpp"
#include "voxroad/export/png.hpp"
#include "voxroad/io/png_writer.hpp"

namespace voxroad {
namespace {

/// A decoded image: 8-bit RGBA, rows top to bottom.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;

  Rgb at(int i, int j) const {
    const std::size_t p = 4 * (static_cast<std::size_t>(j) * width + i);
    return {rgba[p], rgba[p + 1], rgba[p + 2]};
  }
  std::uint8_t alpha(int i, int j) const {
    return rgba[4 * (static_cast<std::size_t>(j) * width + i) + 3];
  }
};

Image readPng(const std::string& file) {
  Image image;
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&png, file.c_str()) == 0) {
    ADD_FAILURE() << "cannot read " << file << ": " << png.message;
    return image;
  }
  png.format = PNG_FORMAT_RGBA;
  image.width = static_cast<int>(png.width);
  image.height = static_cast<int>(png.height);
  image.rgba.resize(PNG_IMAGE_SIZE(png));
  if (png_image_finish_read(&png, nullptr, image.rgba.data(), 0, nullptr) == 0) {
    ADD_FAILURE() << "cannot decode " << file << ": " << png.message;
    image = Image{};
  }
  png_image_free(&png);
  return image;
}

std::string show(const Rgb& c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

/// `over` at `alpha` over `under`, per channel.
Rgb blend(const Rgb& under, const Rgb& over, double alpha) {
  const auto mix = [alpha](int u, int o) {
    return static_cast<std::uint8_t>(std::lround((1.0 - alpha) * u + alpha * o));
  };
  return {mix(under.r, over.r), mix(under.g, over.g), mix(under.b, over.b)};
}

bool near(const Rgb& got, const Rgb& want, int tol) {
  return std::abs(got.r - want.r) <= tol && std::abs(got.g - want.g) <= tol &&
         std::abs(got.b - want.b) <= tol;
}

/// Signs of the channel differences (r - g, g - b, r - b): the hue's channel ordering.
std::array<int, 3> ordering(const Rgb& c) {
  const auto sign = [](int d) { return d > 4 ? 1 : d < -4 ? -1 : 0; };
  return {sign(c.r - c.g), sign(c.g - c.b), sign(c.r - c.b)};
}

int brightness(const Rgb& c) {
  return c.r + c.g + c.b;
}

// Layout of the 4 m x 4 m map (docs/exports.md): margin 4 % of 4 m = 0.16 m; the picture spans
// x in [-0.16, 4.16] and y in [-0.4, 4.16] (the scale bar band is 2.5 margins). At 432 px
// wide that is 100 px per metre and 456 px high.
constexpr int kWidthPx = 432;
constexpr double kPxPerM = 100.0;
constexpr double kLeftM = -0.16;
constexpr double kTopM = 4.16;

/// The pixel containing world point (x, y).
std::pair<int, int> pixelAt(double x_m, double y_m) {
  return {static_cast<int>(std::floor((x_m - kLeftM) * kPxPerM)),
          static_cast<int>(std::floor((kTopM - y_m) * kPxPerM))};
}

Rgb colourAt(const Image& image, double x_m, double y_m) {
  const auto [i, j] = pixelAt(x_m, y_m);
  return image.at(i, j);
}

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kGrey{128, 128, 128};

// The slice at z = 0.5 of the hand-built roadmap, kWidthPx wide, with the path from `from` to
// `to` drawn, written as `name` and read back.
Image sliceWithPath(const Eigen::Vector3d& from, const Eigen::Vector3d& to, bool path_regions_only,
                    const std::string& name) {
  PngOptions options;
  options.z_m = 0.5;
  options.width_px = kWidthPx;
  options.path_m = {from, to};
  options.path_regions_only = path_regions_only;
  const std::string path = (test::tempDir() / name).string();
  writePng(test::handBuiltSliceRoadmap(), path, options);
  return readPng(path);
}

TEST(PngExport, DrawsVoxelsBlendedRegionsOutlinesPathAndScaleBar) {
  const Image image = sliceWithPath(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(3.5, 1.5, 0.5),
                                    false, "slice.png");
  ASSERT_EQ(image.width, kWidthPx);
  ASSERT_EQ(image.height, 456);  // 432 * 4.56 / 4.32: the aspect ratio of the picture
  EXPECT_EQ(image.alpha(0, 0), 255);

  // Occupied voxels of layer 0 (north up: voxel (3, 0) is bottom right, (0, 3) top left).
  EXPECT_TRUE(near(colourAt(image, 3.5, 0.5), kGrey, 0)) << show(colourAt(image, 3.5, 0.5));
  EXPECT_TRUE(near(colourAt(image, 0.5, 3.5), kGrey, 0)) << show(colourAt(image, 0.5, 3.5));
  EXPECT_TRUE(near(colourAt(image, 1.5, 3.5), kGrey, 0));
  // Free voxel (3, 3) of layer 0 in no region: white. Voxel (2, 2, 1) is in the other layer.
  EXPECT_TRUE(near(colourAt(image, 3.5, 3.5), kWhite, 0)) << show(colourAt(image, 3.5, 3.5));
  EXPECT_FALSE(near(colourAt(image, 2.5, 2.5), kGrey, 20)) << show(colourAt(image, 2.5, 2.5));

  // Region 0 alone at (1.5, 1.5): its colour at 0.35 over white, with the palette's channel
  // ordering (so r, g, b are not swapped).
  const Rgb c0 = regionColour(0), c1 = regionColour(1);
  const Rgb got0 = colourAt(image, 1.5, 1.5);
  EXPECT_TRUE(near(got0, blend(kWhite, c0, 0.35), 2)) << show(got0) << " vs " << show(c0);
  EXPECT_EQ(ordering(got0), ordering(c0)) << show(got0) << " vs " << show(c0);
  EXPECT_LT(brightness(got0), brightness(kWhite) - 30);
  EXPECT_GT(brightness(got0), brightness(c0) + 30);
  // Both regions at (2.5, 1.5): region 1 blended over region 0.
  const Rgb got01 = colourAt(image, 2.5, 1.5);
  EXPECT_TRUE(near(got01, blend(blend(kWhite, c0, 0.35), c1, 0.35), 2)) << show(got01);
  // Region 1 alone at (3.5, 1.2).
  const Rgb got1 = colourAt(image, 3.5, 1.2);
  EXPECT_TRUE(near(got1, blend(kWhite, c1, 0.35), 2)) << show(got1) << " vs " << show(c1);

  // Region 0's east edge x = 3 at y = 2.5 is outlined darker than its fill.
  const auto [edge_i, edge_j] = pixelAt(3.0, 2.5);
  int darkest = brightness(kWhite);
  for (int i = edge_i - 2; i <= edge_i + 2; ++i)
    darkest = std::min(darkest, brightness(image.at(i, edge_j)));
  EXPECT_LT(darkest, brightness(got0) - 40);

  // The path (0.5, 0.5) -> (3.5, 1.5): dark on the segment, not beside it.
  for (double t : {0.15, 0.3, 0.62, 0.9}) {
    const double x = 0.5 + 3.0 * t, y = 0.5 + 1.0 * t;
    const Rgb c = colourAt(image, x, y);
    EXPECT_LT(brightness(c), 3 * 60) << "t = " << t << ": " << show(c);
    EXPECT_GT(brightness(colourAt(image, x, y + 0.1)), 3 * 100) << "t = " << t;
  }

  // Scale bar: 1 m (a quarter of 4 m), at y = -1.2 margins below the map, from x = 0.
  EXPECT_LT(brightness(colourAt(image, 0.5, -0.192)), 3 * 60);
  EXPECT_LT(brightness(colourAt(image, 0.95, -0.192)), 3 * 60);
  EXPECT_TRUE(near(colourAt(image, 1.02, -0.192), kWhite, 0));  // ends at 1 m; the label later
  // Top margin: white.
  EXPECT_TRUE(near(colourAt(image, 2.0, 4.1), kWhite, 0));
}

// The start and goal discs in their colours; with path_regions_only region 1 (off the path)
// is not drawn: its pixel shows white.
TEST(PngExport, EndMarkersAndPathRegionsOnly) {
  const Image image = sliceWithPath(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(1.5, 2.5, 0.5),
                                    true, "markers.png");
  const Rgb start = colourAt(image, 0.5, 0.5);
  const Rgb goal = colourAt(image, 1.5, 2.5);
  EXPECT_TRUE(near(start, Rgb{0x1a, 0x98, 0x50}, 0)) << show(start);
  EXPECT_TRUE(near(goal, Rgb{0xd7, 0x30, 0x27}, 0)) << show(goal);
  EXPECT_TRUE(near(colourAt(image, 3.5, 1.5), kWhite, 0)) << show(colourAt(image, 3.5, 1.5));
  const Image all = sliceWithPath(Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(1.5, 2.5, 0.5),
                                  false, "markers_all.png");
  EXPECT_FALSE(near(colourAt(all, 3.5, 1.5), kWhite, 10));
}

TEST(PngExport, UpperLayerShowsItsOwnVoxelsAndOnlyTheRegionsItCuts) {
  const Roadmap rm = test::handBuiltSliceRoadmap();
  PngOptions options;
  options.z_m = 1.5;
  options.width_px = kWidthPx;
  options.fill_opacity = 0.6;
  const std::string path = (test::tempDir() / "upper.png").string();
  writePng(rm, path, options);
  const Image image = readPng(path);
  ASSERT_EQ(image.width, kWidthPx);
  EXPECT_TRUE(near(colourAt(image, 2.5, 2.5), kGrey, 0)) << show(colourAt(image, 2.5, 2.5));
  EXPECT_TRUE(near(colourAt(image, 3.5, 0.5), kWhite, 0)) << show(colourAt(image, 3.5, 0.5));
  EXPECT_TRUE(near(colourAt(image, 1.5, 1.5), kWhite, 0)) << show(colourAt(image, 1.5, 1.5));
  const Rgb got1 = colourAt(image, 3.0, 1.5);
  EXPECT_TRUE(near(got1, blend(kWhite, regionColour(1), 0.6), 2)) << show(got1);
  EXPECT_EQ(ordering(got1), ordering(regionColour(1)));
}

TEST(PngExport, DefaultsGiveTheDocumentedWidthAndAspectRatio) {
  const Roadmap& rm = test::smallExportRoadmap();  // 3 m x 2.5 m
  const std::string path = (test::tempDir() / "default.png").string();
  writePng(rm, path);
  const Image image = readPng(path);
  EXPECT_EQ(image.width, 1000);
  // margin 0.12 m: 3.24 m x 2.92 m.
  EXPECT_EQ(image.height, static_cast<int>(std::lround(1000 * 2.92 / 3.24)));
  // The pillar (voxels x 5..6, y 4..5 of 0.25 m at corner (1, -2)) is grey at mid-height.
  const double scale = 1000 / 3.24;
  const int i = static_cast<int>((1.0 + 1.5 - (1.0 - 0.12)) * scale);
  const int j = static_cast<int>((0.5 + 0.12 - (-2.0 + 1.25)) * scale);
  EXPECT_TRUE(near(image.at(i, j), kGrey, 0)) << show(image.at(i, j));
}

void expectMessage(const std::function<void()>& write, const std::vector<std::string>& parts) {
  try {
    write();
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    for (const std::string& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << p << " in " << e.what();
  }
}

TEST(PngExport, BadOptionsAndUnwritablePathsThrow) {
  const Roadmap rm = test::handBuiltSliceRoadmap();
  const auto dir = test::tempDir();
  const std::string file = (dir / "a.png").string();
  PngOptions above;
  above.z_m = 2.5;
  expectMessage([&] { writePng(rm, file, above); }, {"png", "z_m", "2.5"});
  PngOptions opacity;
  opacity.fill_opacity = 1.5;
  expectMessage([&] { writePng(rm, file, opacity); }, {"fill_opacity", "1.5"});
  PngOptions zero;
  zero.width_px = 0;
  expectMessage([&] { writePng(rm, file, zero); }, {"width_px", "0"});
  PngOptions huge;
  huge.width_px = 20000;
  expectMessage([&] { writePng(rm, file, huge); }, {"width_px", "20000", "16384"});
  PngOptions nan_path;
  nan_path.path_m = {Eigen::Vector3d(0, std::numeric_limits<double>::quiet_NaN(), 0)};
  expectMessage([&] { writePng(rm, file, nan_path); }, {"path", "not finite"});
  EXPECT_FALSE(std::filesystem::exists(file));  // nothing written on bad options
  const std::string bad = (dir / "missing" / "c.png").string();
  expectMessage([&] { writePng(rm, bad); }, {bad});
}

TEST(PngWriter, WritesRgbaPixelsAndRejectsBadSizes) {
  const auto dir = test::tempDir();
  const std::string file = (dir / "tiny.png").string();
  const std::vector<std::uint8_t> rgba = {255, 0, 0,   255, 0,  255, 0,  128,  // row 0
                                          0,   0, 255, 255, 10, 20,  30, 0};   // row 1
  writePngRgba(file, 2, 2, rgba);
  const Image image = readPng(file);
  ASSERT_EQ(image.width, 2);
  ASSERT_EQ(image.height, 2);
  EXPECT_EQ(image.rgba, rgba);
  expectMessage([&] { writePngRgba(file, 2, 3, rgba); }, {file, "16 bytes", "expected 24"});
  expectMessage([&] { writePngRgba(file, 0, 2, {}); }, {file, "0 x 2"});
  expectMessage([&] { writePngRgba(file, -1, 1, {}); }, {file, "-1 x 1"});
  const std::string bad = (dir / "missing" / "t.png").string();
  expectMessage([&] { writePngRgba(bad, 2, 2, rgba); }, {bad, "cannot open"});
}

}  // namespace
}  // namespace voxroad
