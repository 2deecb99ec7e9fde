// Small helpers shared by the test executables.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace voxroad::test {

/// The shared maps folder, or an empty string when it is absent (tests then skip).
inline std::string sharedMapsDir() {
  const std::filesystem::path dir(VOXROAD_SHARED_MAPS_DIR);
  return std::filesystem::is_directory(dir) ? dir.string() : std::string();
}

/// Path of a file below the shared maps folder, or "" if the folder or file is absent.
inline std::string sharedMap(const std::string& relative) {
  const std::string dir = sharedMapsDir();
  if (dir.empty()) return {};
  const std::filesystem::path p = std::filesystem::path(dir) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

/// Path of a map shipped with the project (maps/).
inline std::string projectMap(const std::string& relative) {
  return (std::filesystem::path(VOXROAD_PROJECT_MAPS_DIR) / relative).string();
}

/// A fresh, empty temporary folder unique to the running test (never in the source tree).
inline std::filesystem::path tempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::filesystem::path dir = std::filesystem::temp_directory_path() / "voxroad_tests" /
                              (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace voxroad::test

/// Skips the current test with a message when a shared map is missing.
#define VOXROAD_REQUIRE_SHARED(path_var, relative)                   \
  const std::string path_var = ::voxroad::test::sharedMap(relative); \
  if (path_var.empty())                                              \
  GTEST_SKIP() << "shared map '" << (relative) << "' not found under " VOXROAD_SHARED_MAPS_DIR
