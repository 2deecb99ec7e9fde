#include "voxroad/io/query_csv.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <string>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

namespace fs = std::filesystem;

using test::writeBytes;

/// Expects readQueryCsv to throw an InputError naming the file and every given fragment.
void expectReadError(const fs::path& file, std::initializer_list<std::string> fragments) {
  test::expectInputError(
      file, [](const std::string& p) { (void)readQueryCsv(p); }, fragments);
}

TEST(QueryCsv, ReadsStartsAndGoalsWithTheirLines) {
  const fs::path file = writeBytes(test::tempDir() / "q.csv",
                                   "\xEF\xBB\xBF# two queries\r\n"
                                   "start_x, start_y, start_z, goal_x, goal_y, goal_z\r\n"
                                   "3,6,6,47,6,6\r\n\r\n# the second\n"
                                   " 0.1 , -2, +3, 1e1, 5, 0.3\n");
  const QueryCsv q = readQueryCsv(file.string());
  EXPECT_EQ(q.dimensions, 3);
  ASSERT_EQ(q.starts.size(), 2U);
  ASSERT_EQ(q.goals.size(), 2U);
  EXPECT_EQ(q.starts[0], Vec3(3, 6, 6));
  EXPECT_EQ(q.goals[0], Vec3(47, 6, 6));
  EXPECT_EQ(q.starts[1], Vec3(0.1, -2, 3));
  EXPECT_EQ(q.goals[1], Vec3(10, 5, 0.3));
  EXPECT_EQ(q.lines, (std::vector<std::size_t>{3, 6}));
}

TEST(QueryCsv, ReadsPlanarPoints) {
  const fs::path file =
      writeBytes(test::tempDir() / "q2.csv", "start_x,start_y,goal_x,goal_y\n-1.5,-0.5,1.5,0.5\n");
  const QueryCsv q = readQueryCsv(file.string());
  EXPECT_EQ(q.dimensions, 2);
  ASSERT_EQ(q.starts.size(), 1U);
  EXPECT_EQ(q.starts[0], Vec3(-1.5, -0.5, 0));
  EXPECT_EQ(q.goals[0], Vec3(1.5, 0.5, 0));
}

TEST(QueryCsv, Errors) {
  const fs::path dir = test::tempDir();
  const std::string h = "start_x,start_y,start_z,goal_x,goal_y,goal_z\n";
  expectReadError(dir / "missing.csv", {"cannot open"});
  expectReadError(writeBytes(dir / "empty.csv", ""), {"line 1", "header"});
  expectReadError(writeBytes(dir / "nohdr.csv", "1,2,3,4,5,6\n"), {"line 1", "header", "1,2,3"});
  expectReadError(writeBytes(dir / "path.csv", "x,y,z\n1,2,3\n"), {"line 1", "start_x"});
  expectReadError(writeBytes(dir / "only.csv", h + "# none\n"), {"line 3", "no query"});
  expectReadError(writeBytes(dir / "five.csv", h + "1,2,3,4,5,6\n1,2,3,4,5\n"),
                  {"line 3", "6 comma-separated"});
  expectReadError(writeBytes(dir / "seven.csv", h + "1,2,3,4,5,6,7\n"), {"line 2", "6 comma"});
  expectReadError(writeBytes(dir / "word.csv", h + "1,2,abc,4,5,6\n"),
                  {"line 2", "field 3", "abc"});
  expectReadError(writeBytes(dir / "nan.csv", h + "1,2,3,nan,5,6\n"), {"line 2", "finite"});
  expectReadError(writeBytes(dir / "big.csv", h + "1,2,3,4,1e999,6\n"), {"line 2", "field 5"});
  expectReadError(writeBytes(dir / "planar.csv", "start_x,start_y,goal_x,goal_y\n1,2,3\n"),
                  {"line 2", "4 comma-separated"});
  expectReadError(writeBytes(dir / "trailing.csv", h + "1,2,3,4,5,6,\n"), {"line 2", "6 comma"});
  expectReadError(writeBytes(dir / "hole.csv", h + "1,2,,4,5,6\n"), {"line 2", "field 3", "''"});
  expectReadError(writeBytes(dir / "hdr_comma.csv", h.substr(0, h.size() - 1) + ",\n1,2,3,4,5,6\n"),
                  {"line 1", "header"});
}

}  // namespace
}  // namespace voxroad
