#include "voxroad/io/path_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <string>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

namespace fs = std::filesystem;

using test::readBytes;
using test::writeBytes;

bool bitEqual(double a, double b) {
  return std::memcmp(&a, &b, sizeof(double)) == 0;
}

/// Expects readPathCsv to throw an InputError naming the file and every given fragment.
void expectReadError(const fs::path& file, std::initializer_list<std::string> fragments) {
  test::expectInputError(
      file, [](const std::string& p) { readPathCsv(p); }, fragments);
}

TEST(PathCsv, ReadsSharedForestPathExactly) {
  VOXROAD_REQUIRE_SHARED(path, "forest/paths/forest_00.path.csv");
  const std::vector<Vec3> p = readPathCsv(path);
  ASSERT_EQ(p.size(), 154u);
  EXPECT_TRUE(bitEqual(p[0].x(), 3.0) && bitEqual(p[0].y(), 6.0) && bitEqual(p[0].z(), 6.0));
  // "3.15,6.1499999999999995,6.1499999999999995": (10 + 0.5) * 0.3 and (20 + 0.5) * 0.3.
  EXPECT_TRUE(bitEqual(p[1].x(), 3.15));
  EXPECT_TRUE(bitEqual(p[1].y(), (20 + 0.5) * 0.3));
  EXPECT_TRUE(bitEqual(p[1].y(), 6.1499999999999995));
  EXPECT_TRUE(bitEqual(p.back().x(), 47.0));
}

TEST(PathCsv, WriterReproducesSharedFileBytes) {
  VOXROAD_REQUIRE_SHARED(path, "forest/paths/forest_00.path.csv");
  const fs::path out = test::tempDir() / "copy.csv";
  writePathCsv(readPathCsv(path), out.string());
  EXPECT_EQ(readBytes(out), readBytes(path));  // both are shortest round-trip text
}

TEST(PathCsv, RoundTripIsBitExact) {
  const std::vector<Vec3> points = {
      Vec3(0.1, 1.0 / 3.0, -2.0 / 7.0), Vec3(1e-300, 5e-324, -0.0),
      Vec3(std::numeric_limits<double>::max(), std::numeric_limits<double>::min(), M_PI),
      Vec3(123456789.125, -1e21, 1e-7)};
  const fs::path file = test::tempDir() / "p.csv";
  writePathCsv(points, file.string());
  EXPECT_EQ(readBytes(file).substr(0, 6), "x,y,z\n");
  const std::vector<Vec3> back = readPathCsv(file.string());
  ASSERT_EQ(back.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      EXPECT_TRUE(bitEqual(back[i][a], points[i][a])) << i << "," << a << ": " << back[i][a];
    }
  }
}

TEST(PathCsv, ToleratesSpacesCrlfAndBlankLines) {
  const fs::path file =
      writeBytes(test::tempDir() / "p.csv", "x, y, z\r\n 1.5 , -2,+3\r\n\r\n4,5e1,6\r\n");
  const std::vector<Vec3> p = readPathCsv(file.string());
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0], Vec3(1.5, -2.0, 3.0));
  EXPECT_EQ(p[1], Vec3(4.0, 50.0, 6.0));
}

TEST(PathCsv, Errors) {
  const fs::path dir = test::tempDir();
  expectReadError(dir / "missing.csv", {"cannot open"});
  expectReadError(writeBytes(dir / "empty.csv", ""), {"line 1", "header"});
  expectReadError(writeBytes(dir / "nohdr.csv", "1,2,3\n"), {"line 1", "header"});
  expectReadError(writeBytes(dir / "hdr.csv", "a,b,c\n1,2,3\n"), {"line 1", "header"});
  expectReadError(writeBytes(dir / "only.csv", "x,y,z\n"), {"line 2", "empty"});
  expectReadError(writeBytes(dir / "two.csv", "x,y,z\n1,2,3\n1,2\n"), {"line 3", "3 comma"});
  expectReadError(writeBytes(dir / "four.csv", "x,y,z\n1,2,3,4\n"), {"line 2", "3 comma"});
  expectReadError(writeBytes(dir / "word.csv", "x,y,z\n1,abc,3\n"), {"line 2", "column y", "abc"});
  expectReadError(writeBytes(dir / "junk.csv", "x,y,z\n1,2,3.5q\n"), {"line 2", "column z"});
  expectReadError(writeBytes(dir / "blank.csv", "x,y,z\n,2,3\n"), {"line 2", "column x"});
  expectReadError(writeBytes(dir / "nan.csv", "x,y,z\n1,2,3\nnan,2,3\n"), {"line 3", "finite"});
  expectReadError(writeBytes(dir / "inf.csv", "x,y,z\n1,inf,3\n"), {"line 2", "finite"});
  expectReadError(writeBytes(dir / "big.csv", "x,y,z\n1,1e999,3\n"), {"line 2", "column y"});
}

TEST(PathCsv, WriterRejectsNonFinite) {
  const fs::path file = test::tempDir() / "p.csv";
  EXPECT_THROW(writePathCsv({Vec3(1, std::nan(""), 2)}, file.string()), InputError);
  EXPECT_THROW(writePathCsv({Vec3(1, 2, 3)}, (test::tempDir() / "nodir" / "p.csv").string()),
               InputError);
}

}  // namespace
}  // namespace voxroad
