// Atomic outputs: the target changes only on commit, whole; a failed or abandoned write leaves
// the previous file and no temporary file; devices are written in place with their errors.
#include "internal/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_util.hpp"
#include "voxroad/error.hpp"

namespace voxroad {
namespace {

namespace fs = std::filesystem;

std::size_t filesIn(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), {}));
}

TEST(AtomicFile, TargetChangesOnlyOnCommit) {
  const fs::path dir = test::tempDir();
  const fs::path target = dir / "out.txt";
  test::writeBytes(target, "old");
  {
    detail::AtomicFile file(target.string(), "output");
    file.stream() << "new contents";
    EXPECT_EQ(test::readBytes(target), "old");
    EXPECT_EQ(filesIn(dir), 2U);  // the target and the temporary file beside it
    file.commit();
  }
  EXPECT_EQ(test::readBytes(target), "new contents");
  EXPECT_EQ(filesIn(dir), 1U);
}

TEST(AtomicFile, AbandonedWriteLeavesThePreviousFile) {
  const fs::path dir = test::tempDir();
  const fs::path target = dir / "out.vrm";
  test::writeBytes(target, "previous");
  try {
    detail::AtomicFile file(target.string(), "roadmap file");
    file.stream() << "half of a new fi";
    throw InputError("the writer failed halfway");
  } catch (const InputError&) {
  }
  EXPECT_EQ(test::readBytes(target), "previous");
  EXPECT_EQ(filesIn(dir), 1U);
}

TEST(AtomicFile, KeepsPermissionsAndWritesThroughLinks) {
  const fs::path dir = test::tempDir();
  const fs::path target = dir / "private.json";
  test::writeBytes(target, "old");
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write);
  detail::writeFileAtomically(target.string(), "--json", "new", 3);
  EXPECT_EQ(test::readBytes(target), "new");
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  const fs::path link = dir / "link.json";
  fs::create_symlink(target, link);
  detail::writeFileAtomically(link.string(), "--json", "through", 7);
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(test::readBytes(target), "through");
  EXPECT_EQ(filesIn(dir), 2U);
}

TEST(AtomicFile, FolderDeviceAndMissingFolder) {
  const fs::path dir = test::tempDir();
  test::expectInputErrorWith([&] { detail::AtomicFile file(dir.string(), "--json"); },
                             "is a folder, not a file");
  test::expectInputErrorWith(
      [&] { detail::AtomicFile file((dir / "no" / "such" / "x").string(), "--json"); },
      "cannot open for writing");
  // A full device: the error comes at the latest when the data is flushed.
  if (fs::exists("/dev/full")) {
    test::expectInputErrorWith(
        [] {
          detail::AtomicFile file("/dev/full", "--json");
          file.stream() << std::string(1 << 16, 'x');
          file.commit();
        },
        "--json '/dev/full': write failed");
  }
  detail::AtomicFile null("/dev/null", "output");
  null.stream() << "discarded";
  EXPECT_NO_THROW(null.commit());
}

}  // namespace
}  // namespace voxroad
