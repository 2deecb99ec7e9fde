#include "voxroad/io/floorplan.hpp"

#include <gtest/gtest.h>
#include <png.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

namespace fs = std::filesystem;

using test::readBytes;
using test::writeBytes;

/// A binary PGM (P5) with the given header text between magic and raster (e.g. "3 2\n255").
std::string pgmP5(const std::string& header, const std::vector<std::uint8_t>& pixels) {
  return "P5\n" + header + "\n" + std::string(pixels.begin(), pixels.end());
}

/// Writes a PNG with libpng's simplified API; `format` is a PNG_FORMAT_* value.
void writePng(const fs::path& p, int width, int height, png_uint_32 format,
              const std::vector<std::uint8_t>& samples) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = format;
  ASSERT_EQ(samples.size(), PNG_IMAGE_SIZE(image));
  ASSERT_NE(png_image_write_to_file(&image, p.string().c_str(), 0, samples.data(), 0, nullptr), 0)
      << image.message;
}

/// A flat map_server yaml for `image` at 0.1 m with origin (0, 0, 0) plus extra lines.
std::string yaml(const std::string& image, const std::string& extra = "") {
  return "image: " + image + "\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n" +
         "occupied_thresh: 0.65\nfree_thresh: 0.196\n" + extra;
}

/// Options for a 3-layer storey at 0.1 m (floor, one plan layer, ceiling).
FloorplanOptions threeLayers(UnknownPolicy unknown = UnknownPolicy::kOccupied) {
  FloorplanOptions o;
  o.height_m = 0.3;
  o.unknown = unknown;
  return o;
}

/// The plan layer z = k of a grid as one string per row, top row (max y) first: '#' occupied,
/// '.' free.
std::vector<std::string> layerRows(const OccupancyGrid& g, int k) {
  std::vector<std::string> rows;
  for (int y = g.ny() - 1; y >= 0; --y) {
    std::string row;
    for (int x = 0; x < g.nx(); ++x) {
      row += g.isFree(x, y, k) ? '.' : '#';
    }
    rows.push_back(row);
  }
  return rows;
}

/// Expects readFloorplan to throw an InputError containing every fragment.
void expectError(const fs::path& file, std::initializer_list<std::string> fragments,
                 const FloorplanOptions& options = threeLayers()) {
  test::expectInputError(
      file, [&](const std::string& p) { (void)readFloorplan(p, options); }, fragments);
}

// A 3 x 2 plan; top row: occupied, free, unknown; bottom row: free, free, occupied.
const std::vector<std::uint8_t> kPlan = {0, 254, 205, 254, 254, 0};
const std::vector<std::string> kPlanRows = {"#.#", "..#"};  // unknown -> occupied
const std::vector<std::string> kPlanRowsUnknownFree = {"#..", "..#"};

TEST(FloorplanTest, PgmWithCommentsEverywhereInTheHeader) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm",
             "P5\n# CREATOR: GIMP PNM Filter Version 1.1\n3 # width\n"
             "# a comment line between the sizes\n2\n#before maxval\n255\n" +
                 std::string(kPlan.begin(), kPlan.end()));
  writeBytes(dir / "plan.yaml", yaml("plan.pgm"));
  const OccupancyGrid g = readFloorplan((dir / "plan.yaml").string(), threeLayers());
  EXPECT_EQ(g.dims(), Vec3i(3, 2, 3));
  EXPECT_DOUBLE_EQ(g.resolutionM(), 0.1);
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
  EXPECT_EQ(layerRows(g, 1), kPlanRows);
  // Row 0 of the image is the top: pixel (0, 0) is voxel (0, 1), pixel (2, 1) is voxel (2, 0).
  EXPECT_TRUE(g.isOccupied({0, 1, 1}));
  EXPECT_TRUE(g.isOccupied({2, 0, 1}));
  EXPECT_TRUE(g.isFree({0, 0, 1}));
}

// A yaml saved on another machine names an absolute image path that does not exist here: the
// image of the same name next to the yaml is read, with a warning; without it, the error names
// the path.
TEST(FloorplanTest, AbsoluteImagePathFallsBackToTheYamlFolder) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", "P5\n3 2\n255\n" + std::string(kPlan.begin(), kPlan.end()));
  writeBytes(dir / "plan.yaml", yaml("/home/elsewhere/maps/plan.pgm"));
  FloorplanOptions o = threeLayers();
  std::vector<std::string> warnings;
  o.on_warning = [&](const std::string& w) { warnings.push_back(w); };
  const OccupancyGrid g = readFloorplan((dir / "plan.yaml").string(), o);
  EXPECT_EQ(layerRows(g, 1), kPlanRows);
  ASSERT_EQ(warnings.size(), 1U);
  EXPECT_NE(warnings[0].find("'/home/elsewhere/maps/plan.pgm' does not exist"), std::string::npos)
      << warnings[0];
  writeBytes(dir / "other.yaml", yaml("/home/elsewhere/maps/missing.pgm"));
  test::expectInputErrorWith([&] { (void)readFloorplan((dir / "other.yaml").string(), o); },
                             "image file '/home/elsewhere/maps/missing.pgm' not found");
}

// A yaml resolution outside the voxel-size range is refused before anything is sized from it
// (fuzzing: 5.3e49 m, resampled to 0.1 m, overflowed the cell count).
TEST(FloorplanTest, ResolutionOutOfRangeIsRefused) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", "P5\n3 2\n255\n" + std::string(kPlan.begin(), kPlan.end()));
  writeBytes(dir / "plan.yaml", "image: plan.pgm\nresolution: 5.3e49\n");
  FloorplanOptions o = threeLayers();
  o.resolution_m = 0.1;
  test::expectInputErrorWith([&] { (void)readFloorplan((dir / "plan.yaml").string(), o); },
                             "'resolution': must be between 0.001 and 1000 m, got 5.3e+49");
}

TEST(FloorplanTest, AsciiPgmMatchesBinary) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm",
             "P2\n# ascii\n3 2\n255\n0 254 205\n# comment in the raster\n"
             "254\t254 0\n");
  writeBytes(dir / "plan.yaml", yaml("plan.pgm"));
  const OccupancyGrid g = readFloorplan((dir / "plan.yaml").string(), threeLayers());
  EXPECT_EQ(layerRows(g, 1), kPlanRows);
}

TEST(FloorplanTest, SmallMaxvalIsScaled) {
  const fs::path dir = test::tempDir();
  // maxval 15: 15 is white (free), 0 black (occupied), 12 is p = 0.2 (unknown).
  writeBytes(dir / "plan.pgm", "P2 3 1 15 15 0 12");
  writeBytes(dir / "plan.yaml", yaml("plan.pgm"));
  EXPECT_EQ(
      layerRows(readFloorplan((dir / "plan.yaml").string(), threeLayers(UnknownPolicy::kFree)), 1),
      std::vector<std::string>{".#."});
  EXPECT_EQ(layerRows(readFloorplan((dir / "plan.yaml").string(), threeLayers()), 1),
            std::vector<std::string>{".##"});
}

TEST(FloorplanTest, TrinaryUnknownFollowsThePolicy) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 2\n255", kPlan));
  writeBytes(dir / "plan.yaml", yaml("plan.pgm", "mode: trinary\n"));
  const fs::path y = dir / "plan.yaml";
  EXPECT_EQ(layerRows(readFloorplan(y.string(), threeLayers()), 1), kPlanRows);
  EXPECT_EQ(layerRows(readFloorplan(y.string(), threeLayers(UnknownPolicy::kFree)), 1),
            kPlanRowsUnknownFree);
}

TEST(FloorplanTest, ResolutionOptionResamplesAYamlPlanConservatively) {
  // A 4 x 3 plan at 0.1 m, top row first: "#...", "....", "...#".
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm",
             pgmP5("4 3\n255", {0, 254, 254, 254, 254, 254, 254, 254, 254, 254, 254, 0}));
  writeBytes(dir / "plan.yaml", yaml("plan.pgm"));
  const std::string y = (dir / "plan.yaml").string();
  FloorplanOptions o = threeLayers();
  o.resolution_m = 0.1;  // the yaml's own resolution: unchanged
  EXPECT_EQ(layerRows(readFloorplan(y, o), 1), (std::vector<std::string>{"#...", "....", "...#"}));
  // Coarser: 2 x 2 cells of 0.2 m; a cell is occupied if any pixel under it is, and the top
  // row reaches beyond the plan's 0.3 m (occupied).
  o.resolution_m = 0.2;
  o.height_m = 0.6;
  const OccupancyGrid coarse = readFloorplan(y, o);
  EXPECT_EQ(coarse.nx(), 2);
  EXPECT_EQ(coarse.ny(), 2);
  EXPECT_EQ(coarse.nz(), 3);
  EXPECT_DOUBLE_EQ(coarse.resolutionM(), 0.2);
  EXPECT_EQ(layerRows(coarse, 1), (std::vector<std::string>{"##", ".#"}));
  // Finer: every pixel becomes 2 x 2 cells of 0.05 m, nothing more.
  o.resolution_m = 0.05;
  o.height_m = 0.15;
  const OccupancyGrid fine = readFloorplan(y, o);
  EXPECT_EQ(layerRows(fine, 1), (std::vector<std::string>{"##......", "##......", "........",
                                                          "........", "......##", "......##"}));
}

TEST(FloorplanTest, NegateSwapsBlackAndWhite) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 1\n255", {0, 255, 205}));
  writeBytes(dir / "plan.yaml",
             "image: plan.pgm\nresolution: 0.1\norigin: [0, 0, 0]\n"
             "negate: 1\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  // negate: p = value / 255, so black is free, white occupied, 205 (p = 0.80) occupied.
  EXPECT_EQ(
      layerRows(readFloorplan((dir / "plan.yaml").string(), threeLayers(UnknownPolicy::kFree)), 1),
      std::vector<std::string>{".##"});
}

TEST(FloorplanTest, AntialiasedGreysUseTheThresholds) {
  const fs::path dir = test::tempDir();
  // p = (255 - v) / 255: 89 -> 0.651 occupied, 90 -> 0.647 unknown, 205 -> 0.196078 unknown,
  // 206 -> 0.192 free; with free_thresh 0.25 (nav2 depot) 192 -> 0.247 is free too.
  const std::vector<std::uint8_t> greys = {0, 89, 90, 191, 192, 205, 206, 255};
  writeBytes(dir / "plan.pgm", pgmP5("8 1\n255", greys));
  writeBytes(dir / "a.yaml", yaml("plan.pgm"));
  writeBytes(dir / "b.yaml",
             "image: plan.pgm\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\n"
             "occupied_thresh: 0.65\nfree_thresh: 0.25\n");
  const FloorplanOptions o = threeLayers(UnknownPolicy::kOccupied);
  EXPECT_EQ(layerRows(readFloorplan((dir / "a.yaml").string(), o), 1),
            std::vector<std::string>{"######.."});
  EXPECT_EQ(layerRows(readFloorplan((dir / "b.yaml").string(), o), 1),
            std::vector<std::string>{"####...."});
  EXPECT_EQ(
      layerRows(readFloorplan((dir / "a.yaml").string(), threeLayers(UnknownPolicy::kFree)), 1),
      std::vector<std::string>{"##......"});
}

TEST(FloorplanTest, RawModeReadsOccupancyPercentages) {
  const fs::path dir = test::tempDir();
  // raw: value / 100 against the thresholds; above 100 (map_saver's 255) is unknown.
  writeBytes(dir / "plan.pgm", pgmP5("6 1\n255", {0, 19, 20, 66, 100, 255}));
  writeBytes(dir / "plan.yaml", yaml("plan.pgm", "mode: raw\n"));
  EXPECT_EQ(
      layerRows(readFloorplan((dir / "plan.yaml").string(), threeLayers(UnknownPolicy::kFree)), 1),
      std::vector<std::string>{"...##."});
  EXPECT_EQ(layerRows(readFloorplan((dir / "plan.yaml").string(), threeLayers()), 1),
            std::vector<std::string>{"..####"});
}

TEST(FloorplanTest, RgbPngAveragesTheChannels) {
  const fs::path dir = test::tempDir();
  // Means: green (0,255,0) 85 -> p 0.667 occupied (its luminance would make it unknown);
  // white free; (255,255,0) 170 -> p 0.333 unknown; (200,255,255) 236.7 free; black occupied.
  const std::vector<std::uint8_t> rgb = {0,   255, 0,   255, 255, 255, 255, 255, 0,
                                         200, 255, 255, 0,   0,   0,   255, 255, 255};
  writePng(dir / "plan.png", 3, 2, PNG_FORMAT_RGB, rgb);
  writeBytes(dir / "plan.yaml", yaml("plan.png"));
  const OccupancyGrid g = readFloorplan((dir / "plan.yaml").string(), threeLayers());
  EXPECT_EQ(layerRows(g, 1), (std::vector<std::string>{"#.#", ".#."}));
}

TEST(FloorplanTest, GreyAndRgbaPng) {
  const fs::path dir = test::tempDir();
  writePng(dir / "grey.png", 3, 2, PNG_FORMAT_GRAY, kPlan);
  writeBytes(dir / "grey.yaml", yaml("grey.png"));
  EXPECT_EQ(layerRows(readFloorplan((dir / "grey.yaml").string(), threeLayers()), 1), kPlanRows);

  // RGBA: alpha is not averaged in; in scale mode a fully transparent pixel is unknown.
  const std::vector<std::uint8_t> rgba = {255, 255, 255, 255, 255, 255, 255, 0, 0, 0, 0, 0};
  writePng(dir / "rgba.png", 3, 1, PNG_FORMAT_RGBA, rgba);
  writeBytes(dir / "trinary.yaml", yaml("rgba.png"));
  writeBytes(dir / "scale.yaml", yaml("rgba.png", "mode: scale\n"));
  EXPECT_EQ(layerRows(readFloorplan((dir / "trinary.yaml").string(), threeLayers()), 1),
            std::vector<std::string>{"..#"});
  EXPECT_EQ(layerRows(readFloorplan((dir / "scale.yaml").string(), threeLayers()), 1),
            std::vector<std::string>{".##"});
  EXPECT_EQ(
      layerRows(readFloorplan((dir / "scale.yaml").string(), threeLayers(UnknownPolicy::kFree)), 1),
      std::vector<std::string>{"..."});
}

TEST(FloorplanTest, SixteenBitPngIsReducedToEightBits) {
  const fs::path dir = test::tempDir();
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = 3;
  image.height = 1;
  image.format = PNG_FORMAT_LINEAR_Y;                       // 16-bit grey
  const std::vector<png_uint_16> grey = {0, 65535, 50000};  // 50000 >> 8 = 195: unknown
  ASSERT_NE(png_image_write_to_file(&image, (dir / "plan.png").string().c_str(), 0, grey.data(), 0,
                                    nullptr),
            0)
      << image.message;
  writeBytes(dir / "plan.yaml", yaml("plan.png"));
  EXPECT_EQ(layerRows(readFloorplan((dir / "plan.yaml").string(), threeLayers()), 1),
            std::vector<std::string>{"#.#"});
}

// Tiny images that declare huge sizes are refused before the image is allocated.
TEST(FloorplanTest, HugeDeclaredImagesAreRefusedBeforeAllocation) {
  const fs::path dir = test::tempDir();
  std::vector<std::uint8_t> grey(4 * 3, 200);
  writePng(dir / "small.png", 4, 3, PNG_FORMAT_GRAY, grey);
  std::string png = readBytes(dir / "small.png");
  // IHDR: length (4) "IHDR" (4) width (4) height (4) ... CRC over type + data (17 bytes).
  const auto put32 = [&](std::size_t at, std::uint32_t v) {
    for (int k = 0; k < 4; ++k)
      png[at + k] = static_cast<char>(v >> (24 - 8 * k));
  };
  put32(16, 40000);
  put32(20, 40000);
  put32(29,
        static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(png.data() + 12), 17)));
  writeBytes(dir / "huge.png", png);
  FloorplanOptions o = threeLayers();
  o.resolution_m = 0.1;
  expectError(dir / "huge.png", {"PNG", "40000 x 40000 pixels cannot be held"}, o);
  writeBytes(dir / "huge.pgm", "P2\n40000 40000\n255\n0 0 0\n");
  expectError(dir / "huge.pgm", {"field 'data'", "truncated", "1600000000 values"}, o);
}

TEST(FloorplanTest, TruncatedPngIsRejected) {
  const fs::path dir = test::tempDir();
  std::vector<std::uint8_t> grey(40 * 30);
  for (std::size_t i = 0; i < grey.size(); ++i) {
    grey[i] = static_cast<std::uint8_t>(i * 7);
  }
  writePng(dir / "full.png", 40, 30, PNG_FORMAT_GRAY, grey);
  const std::string bytes = readBytes(dir / "full.png");
  writeBytes(dir / "cut.png", bytes.substr(0, bytes.size() / 2));
  FloorplanOptions o = threeLayers();
  o.resolution_m = 0.1;
  EXPECT_NO_THROW(readFloorplan((dir / "full.png").string(), o));
  expectError(dir / "cut.png", {"PNG", "truncated"}, o);
}

TEST(FloorplanTest, ExtrusionLayersFloorCeilingAndCorner) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 2\n255", kPlan));
  writeBytes(dir / "plan.yaml",
             "image: plan.pgm\nresolution: 0.05\n"
             "origin: [-10.0, 2.5, 0.0]\nnegate: 0\n"
             "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const std::string y = (dir / "plan.yaml").string();
  FloorplanOptions o;  // 2.5 m at 0.05 m: exactly 50 layers
  const OccupancyGrid g = readFloorplan(y, o);
  EXPECT_EQ(g.dims(), Vec3i(3, 2, 50));
  EXPECT_EQ(g.cornerM(), Vec3(-10.0, 2.5, 0.0));
  EXPECT_EQ(layerRows(g, 0), (std::vector<std::string>{"###", "###"}));
  EXPECT_EQ(layerRows(g, 49), (std::vector<std::string>{"###", "###"}));
  for (int k = 1; k < 49; ++k) {
    EXPECT_EQ(layerRows(g, k), kPlanRows) << "layer " << k;
  }
  // Pixel (1, 1) (free) spans x in [-9.95, -9.9), y in [2.5, 2.55).
  EXPECT_TRUE(g.isFree(g.voxelOf(Vec3(-9.93, 2.52, 1.0))));

  o.height_m = 2.51;  // rounds up to 51 layers
  EXPECT_EQ(readFloorplan(y, o).nz(), 51);
  o.floor = false;
  o.ceiling = false;
  o.height_m = 0.05;  // a single plan layer
  const OccupancyGrid flat = readFloorplan(y, o);
  EXPECT_EQ(flat.nz(), 1);
  EXPECT_EQ(layerRows(flat, 0), kPlanRows);
  o.floor = true;
  o.height_m = 0.1;  // floor + one layer, no ceiling
  const OccupancyGrid open_top = readFloorplan(y, o);
  EXPECT_EQ(open_top.nz(), 2);
  EXPECT_EQ(layerRows(open_top, 1), kPlanRows);
  o.ceiling = true;
  expectError(dir / "plan.yaml", {"height_m", "none left between floor and ceiling"}, o);
}

// A 2D map: one layer holding the plan, whatever the extrusion fields say.
TEST(FloorplanTest, PlanarReadsOneLayer) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 2\n255", kPlan));
  writeBytes(dir / "plan.yaml", "image: plan.pgm\nresolution: 0.05\norigin: [-10.0, 2.5, 0.0]\n");
  FloorplanOptions o;
  o.planar = true;
  const OccupancyGrid g = readFloorplan((dir / "plan.yaml").string(), o);
  EXPECT_EQ(g.dims(), Vec3i(3, 2, 1));
  EXPECT_TRUE(g.frame().isPlanar());
  EXPECT_EQ(layerRows(g, 0), kPlanRows);
  EXPECT_DOUBLE_EQ(g.frame().planeZM(), 0.025);
  o.resolution_m = 0.1;  // resampled, still one layer
  const OccupancyGrid coarse = readFloorplan((dir / "plan.yaml").string(), o);
  EXPECT_EQ(coarse.dims(), Vec3i(2, 1, 1));
}

TEST(FloorplanTest, FourNumberOriginUsesTheFirstThree) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 2\n255", kPlan));
  // The upo_lab robbi_1.yaml quirk, verbatim, then one with visible values.
  writeBytes(dir / "upo.yaml",
             "image: plan.pgm\nresolution: 0.050000\norigin: [0,0, 0.0, 0.0]\n"
             "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n\n");
  writeBytes(dir / "four.yaml", "image: plan.pgm\nresolution: 0.1\norigin: [1.5, -2, 0, 7]\n");
  EXPECT_EQ(readFloorplan((dir / "upo.yaml").string()).cornerM(), Vec3::Zero());
  const OccupancyGrid g = readFloorplan((dir / "four.yaml").string(), threeLayers());
  EXPECT_EQ(g.cornerM(), Vec3(1.5, -2.0, 0.0));
  EXPECT_EQ(layerRows(g, 1), kPlanRows);
}

TEST(FloorplanTest, YamlDefaultsQuotesCommentsAndCrlf) {
  const fs::path dir = test::tempDir();
  fs::create_directories(dir / "img");
  writeBytes(dir / "img" / "plan.pgm", pgmP5("3 2\n255", kPlan));
  writeBytes(dir / "plan.yaml",
             "# written by hand\r\nimage: \"img/plan.pgm\"  # quoted, relative\r\n"
             "resolution: 0.1\r\nunused_field: [1, 2]\r\n");
  const OccupancyGrid g = readFloorplan((dir / "plan.yaml").string(), threeLayers());
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
  EXPECT_EQ(layerRows(g, 1), kPlanRows);

  // An absolute image path is used as it is.
  writeBytes(dir / "abs.yaml",
             "image: " + (dir / "img" / "plan.pgm").string() + "\nresolution: 0.1\n");
  EXPECT_EQ(layerRows(readFloorplan((dir / "abs.yaml").string(), threeLayers()), 1), kPlanRows);
}

// map_server reads its yaml with yaml-cpp; so does voxroad: block and flow lists, quoted keys
// and values, comments anywhere, document markers and fields map_server ignores all work.
TEST(FloorplanTest, YamlWrittenEveryWayMapServerReads) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 2\n255", kPlan));
  const std::vector<std::string> texts = {
      "image: plan.pgm\nresolution: 0.1\norigin:\n  - 1.5\n  - -2\n  - 0.0\n",
      "---\n'image': 'plan.pgm'\n\"resolution\": \"0.1\"\norigin: [ 1.5 , -2, 0 ]  # x y "
      "yaw\n...\n",
      "# map_server fields voxroad does not need\nimage: plan.pgm\nmode: trinary\n"
      "resolution: 0.1\norigin: [1.5, -2, 0]\nnegate: false\noccupied_thresh: 0.65\n"
      "free_thresh: 0.196\nsetting: {a: 1}\nlayers:\n  - floor\n",
      "image: >-\n  plan.pgm\nresolution: 1.0e-1\norigin: [1.5,\n  -2, 0]\n",
  };
  for (std::size_t i = 0; i < texts.size(); ++i) {
    const fs::path path = dir / ("way" + std::to_string(i) + ".yaml");
    writeBytes(path, texts[i]);
    const OccupancyGrid g = readFloorplan(path.string(), threeLayers());
    EXPECT_EQ(g.cornerM(), Vec3(1.5, -2.0, 0.0)) << texts[i];
    EXPECT_EQ(layerRows(g, 1), kPlanRows) << texts[i];
  }
}

TEST(FloorplanTest, BareImageNeedsAResolution) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 2\n255", kPlan));
  expectError(dir / "plan.pgm", {"resolution_m", "bare image"}, FloorplanOptions{});
  FloorplanOptions o = threeLayers();
  o.resolution_m = 0.1;
  const OccupancyGrid g = readFloorplan((dir / "plan.pgm").string(), o);
  EXPECT_EQ(g.dims(), Vec3i(3, 2, 3));
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
  EXPECT_EQ(layerRows(g, 1), kPlanRows);
}

TEST(FloorplanTest, MissingImageNamesTheResolvedPath) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.yaml", yaml("nowhere.pgm"));
  expectError(dir / "plan.yaml",
              {"line 1", "field 'image'", (dir / "nowhere.pgm").string(), "not found"});
}

TEST(FloorplanTest, BrokenPgmsAreRejected) {
  const fs::path dir = test::tempDir();
  const auto check = [&](const std::string& name, const std::string& bytes,
                         std::initializer_list<std::string> fragments) {
    writeBytes(dir / name, bytes);
    writeBytes(dir / (name + ".yaml"), yaml(name));
    expectError(dir / (name + ".yaml"), {"field 'image'", (dir / name).string()});
    FloorplanOptions o = threeLayers();
    o.resolution_m = 0.1;
    expectError(dir / name, fragments, o);
  };
  check("truncated.pgm", pgmP5("3 2\n255", {0, 254, 205, 254}),
        {"PGM", "field 'data'", "truncated", "expected 6 bytes", "got 4"});
  check("ascii_truncated.pgm", "P2\n3 2\n255\n0 1 2 3\n",
        {"field 'data'", "truncated", "expected 6 values"});
  check("ascii_short.pgm", "P2\n3 2\n255\n0 1 2 3 4\n", {"field 'data'", "truncated", "got 5"});
  check("sixteen.pgm", "P5\n1 1\n65535\n\x01\x02", {"field 'maxval'", "16-bit"});
  check("maxval0.pgm", "P5\n1 1\n0\n\x01", {"field 'maxval'", "1..255"});
  check("zero_width.pgm", "P5\n0 2\n255\n", {"field 'width'", "positive"});
  check("zero_height.pgm", "P5\n2 0\n255\n", {"field 'height'", "positive"});
  check("letters.pgm", "P5\n3 two\n255\n", {"field 'height'", "decimal integer", "two"});
  check("above_maxval.pgm", "P2 2 1 100 50 101", {"pixel value 101", "exceeds maxval 100"});
  check("header_cut.pgm", "P5\n3 2\n", {"field 'maxval'", "ends"});
  check("ppm.pgm", "P6\n1 1\n255\nabc", {"field 'magic'", "P6", "not supported"});
  check("text.pgm", "hello world", {"field 'magic'", "not a PGM"});
}

TEST(FloorplanTest, BadYamlFieldsNameTheLine) {
  const fs::path dir = test::tempDir();
  writeBytes(dir / "plan.pgm", pgmP5("3 2\n255", kPlan));
  const auto check = [&](const std::string& name, const std::string& text,
                         std::initializer_list<std::string> fragments) {
    writeBytes(dir / name, text);
    expectError(dir / name, fragments);
  };
  check("no_image.yaml", "resolution: 0.1\n", {"field 'image'", "missing"});
  check("no_res.yaml", "image: plan.pgm\n", {"field 'resolution'", "missing"});
  check("res_text.yaml", "image: plan.pgm\nresolution: fine\n",
        {"line 2", "field 'resolution'", "'fine'", "not a finite number"});
  check("res_zero.yaml", "image: plan.pgm\nresolution: 0\n",
        {"line 2", "field 'resolution'", "positive"});
  check("res_negative.yaml", "image: plan.pgm\nresolution: -0.05\n",
        {"line 2", "field 'resolution'", "positive", "-0.05"});
  check("yaw.yaml", "image: plan.pgm\nresolution: 0.1\norigin: [0, 0, 0.5]\n",
        {"line 3", "field 'origin'", "yaw 0.5", "not 0"});
  check("origin2.yaml", "image: plan.pgm\nresolution: 0.1\norigin: [1, 2]\n",
        {"line 3", "field 'origin'", "got 2 values"});
  check("origin_text.yaml", "image: plan.pgm\nresolution: 0.1\norigin: [1, y, 0]\n",
        {"line 3", "field 'origin'", "value 2 'y'"});
  check("origin_scalar.yaml", "image: plan.pgm\nresolution: 0.1\norigin: 0\n",
        {"line 3", "field 'origin'", "list"});
  check("negate.yaml", "image: plan.pgm\nresolution: 0.1\nnegate: maybe\n",
        {"line 3", "field 'negate'", "maybe"});
  check("thresh.yaml", "image: plan.pgm\nresolution: 0.1\noccupied_thresh: 1.5\n",
        {"line 3", "field 'occupied_thresh'", "[0, 1]"});
  check("thresh_order.yaml",
        "image: plan.pgm\nresolution: 0.1\noccupied_thresh: 0.2\nfree_thresh: 0.3\n",
        {"line 4", "field 'free_thresh'", "above occupied_thresh"});
  check("mode.yaml", "image: plan.pgm\nresolution: 0.1\nmode: fancy\n",
        {"line 3", "field 'mode'", "fancy"});
  check("twice.yaml", "image: plan.pgm\nresolution: 0.1\nresolution: 0.2\n",
        {"line 3", "field 'resolution'", "twice", "line 2"});
  check("not_yaml.yaml", "image: plan.pgm\n resolution: 0.1\n",
        {"line 2", "not valid YAML", "illegal map value"});
  check("short_block.yaml", "image: plan.pgm\nresolution: 0.1\norigin:\n  - 0\n",
        {"line 3", "field 'origin'", "got 1 values"});
  check("open_list.yaml", "image: plan.pgm\nresolution: 0.1\norigin: [0, 0,\n", {"not valid YAML"});
  check("mapping.yaml", "image: plan.pgm\nresolution: {value: 0.1}\n",
        {"line 2", "field 'resolution'", "mappings are not supported"});
  check("nested_list.yaml", "image: plan.pgm\nresolution: 0.1\norigin: [[0], 0, 0]\n",
        {"line 3", "field 'origin'", "single values"});
  check("top_list.yaml", "- image: plan.pgm\n", {"line 1", "'key: value' fields"});
}

TEST(FloorplanTest, OptionsAreValidated) {
  FloorplanOptions o;
  EXPECT_NO_THROW(o.validate());
  o.height_m = 0.0;
  EXPECT_THROW(o.validate(), InputError);
  o = FloorplanOptions{};
  o.resolution_m = -1.0;
  EXPECT_THROW(o.validate(), InputError);
  o = FloorplanOptions{};
  o.unknown = static_cast<UnknownPolicy>(7);
  EXPECT_THROW(o.validate(), InputError);
  EXPECT_THROW(readFloorplan("/nonexistent/voxroad/plan.yaml"), InputError);
}

// ---- Real plans (shared maps folder) --------------------------------------------------------

/// Counts pixel values of an 8-bit PGM's raster (the last width * height bytes of the file).
std::size_t countRaster(const std::string& pgm, std::size_t pixels, int lo, int hi) {
  const std::string bytes = readBytes(pgm);
  const std::string raster = bytes.substr(bytes.size() - pixels);
  return static_cast<std::size_t>(std::count_if(raster.begin(), raster.end(), [&](char c) {
    const int v = static_cast<unsigned char>(c);
    return v >= lo && v <= hi;
  }));
}

std::size_t countFreeInLayer(const OccupancyGrid& g, int k) {
  std::size_t n = 0;
  for (int y = 0; y < g.ny(); ++y) {
    for (int x = 0; x < g.nx(); ++x) {
      n += g.isFree(x, y, k) ? 1 : 0;
    }
  }
  return n;
}

TEST(FloorplanRealTest, WillowGarage) {
  VOXROAD_REQUIRE_SHARED(path, "floorplans/willow_garage/willow-full.yaml");
  const OccupancyGrid g = readFloorplan(path);
  EXPECT_EQ(g.dims(), Vec3i(584, 526, 25));
  EXPECT_DOUBLE_EQ(g.resolutionM(), 0.1);
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
  const std::string pgm = test::sharedMap("floorplans/willow_garage/willow-full.pgm");
  const std::size_t pixels = 584u * 526u;
  // Free: p < 0.196, i.e. value >= 206; occupied: p > 0.65, i.e. value <= 89.
  EXPECT_EQ(countFreeInLayer(g, 1), countRaster(pgm, pixels, 206, 255));
  EXPECT_EQ(countFreeInLayer(g, 0), 0u);
  EXPECT_EQ(countFreeInLayer(g, 24), 0u);
  FloorplanOptions unknown_free;
  unknown_free.unknown = UnknownPolicy::kFree;
  const OccupancyGrid f = readFloorplan(path, unknown_free);
  EXPECT_EQ(pixels - countFreeInLayer(f, 12), countRaster(pgm, pixels, 0, 89));
  // Image row 0 is the top: the first raster byte is voxel (0, 525).
  const std::string bytes = readBytes(pgm);
  const std::string raster = bytes.substr(bytes.size() - pixels);
  for (std::size_t i = 0; i < pixels; i += 997) {
    const int v = static_cast<unsigned char>(raster[i]);
    const Voxel vox{static_cast<int>(i % 584), 525 - static_cast<int>(i / 584), 5};
    if (v >= 206) {
      EXPECT_TRUE(g.isFree(vox)) << i;
    }
    if (v <= 89) {
      EXPECT_TRUE(f.isOccupied(vox)) << i;
    }
  }
}

TEST(FloorplanRealTest, Nav2DepotTrinary) {
  VOXROAD_REQUIRE_SHARED(path, "floorplans/nav2/depot.yaml");
  const OccupancyGrid g = readFloorplan(path);
  EXPECT_EQ(g.dims(), Vec3i(604, 307, 50));
  EXPECT_DOUBLE_EQ(g.resolutionM(), 0.05);
  // free_thresh 0.25: value >= 192 is free, so both 254 and the usual "unknown" 205 (p 0.196)
  // are free in this plan (it holds only 254, 205 and 0).
  EXPECT_EQ(countFreeInLayer(g, 1),
            countRaster(test::sharedMap("floorplans/nav2/depot.pgm"), 604u * 307u, 192, 255));
  EXPECT_EQ(countFreeInLayer(g, 1), 170587u + 8894u);
}

TEST(FloorplanRealTest, AwsSmallWarehouseRgbPng) {
  VOXROAD_REQUIRE_SHARED(path, "floorplans/aws_small_warehouse/map.yaml");
  const OccupancyGrid g = readFloorplan(path);
  EXPECT_EQ(g.dims(), Vec3i(286, 423, 50));
  EXPECT_EQ(g.cornerM(), Vec3(-7.0, -10.5, 0.0));
  const std::size_t free_cells = countFreeInLayer(g, 1);
  EXPECT_GT(free_cells, 286u * 423u / 4);
  EXPECT_LT(free_cells, 286u * 423u);
}

TEST(FloorplanRealTest, UpoLabFourNumberOrigin) {
  VOXROAD_REQUIRE_SHARED(path, "floorplans/upo_lab/robbi_1.yaml");
  const OccupancyGrid g = readFloorplan(path);
  EXPECT_EQ(g.dims(), Vec3i(736, 944, 50));
  EXPECT_EQ(g.cornerM(), Vec3::Zero());
  EXPECT_EQ(countFreeInLayer(g, 1),
            countRaster(test::sharedMap("floorplans/upo_lab/robbi_1.pgm"), 736u * 944u, 206, 255));
}

TEST(FloorplanRealTest, IntelBareImage) {
  VOXROAD_REQUIRE_SHARED(path, "floorplans/radish_slam/intel.pgm");
  expectError(path, {"resolution_m"}, FloorplanOptions{});
  FloorplanOptions o;
  o.resolution_m = 0.05;
  const OccupancyGrid g = readFloorplan(path, o);
  EXPECT_EQ(g.dims(), Vec3i(888, 848, 50));
  EXPECT_EQ(countFreeInLayer(g, 1), countRaster(path, 888u * 848u, 206, 255));
}

TEST(FloorplanProjectTest, ShippedTb3Sandbox) {
  const std::string path = test::projectMap("tb3_sandbox.yaml");
  const OccupancyGrid g = readFloorplan(path);
  EXPECT_EQ(g.dims(), Vec3i(384, 384, 50));
  EXPECT_DOUBLE_EQ(g.resolutionM(), 0.05);
  EXPECT_EQ(g.cornerM(), Vec3(-10.0, -10.0, 0.0));
  // The plan holds 7903 free (254), 138683 unknown (205) and 870 occupied (0) pixels.
  EXPECT_EQ(countFreeInLayer(g, 1), 7903u);
  FloorplanOptions o;
  o.unknown = UnknownPolicy::kFree;
  EXPECT_EQ(countFreeInLayer(readFloorplan(path, o), 1), 384u * 384u - 870u);
}

}  // namespace
}  // namespace voxroad
