// Small helpers shared by the test executables.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <string>

#include "voxroad/error.hpp"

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

/// Writes `bytes` to `p` (binary, truncating) and returns `p`.
inline std::filesystem::path writeBytes(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
  return p;
}

/// Whole file as a string (binary-safe); empty if it cannot be read.
inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Expects `read(file.string())` to throw an InputError naming the file and every fragment.
template <typename Read>
void expectInputError(const std::filesystem::path& file, Read read,
                      std::initializer_list<std::string> fragments) {
  try {
    read(file.string());
    ADD_FAILURE() << "no exception for " << file;
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string()), std::string::npos) << what;
    for (const std::string& f : fragments) {
      EXPECT_NE(what.find(f), std::string::npos) << "missing '" << f << "' in: " << what;
    }
  }
}

/// Expects `call()` to throw an InputError whose message contains `fragment`.
template <typename Call>
void expectInputErrorWith(Call call, const std::string& fragment) {
  try {
    call();
    ADD_FAILURE() << "expected InputError containing '" << fragment << "'";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

}  // namespace voxroad::test

/// Skips the current test with a message when a shared map is missing.
#define VOXROAD_REQUIRE_SHARED(path_var, relative)                   \
  const std::string path_var = ::voxroad::test::sharedMap(relative); \
  if (path_var.empty())                                              \
  GTEST_SKIP() << "shared map '" << (relative) << "' not found under " VOXROAD_SHARED_MAPS_DIR
