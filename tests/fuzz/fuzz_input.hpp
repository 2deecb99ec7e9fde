// Shared by the fuzz targets: each writes its input to a file (the readers take paths) and
// calls a reader; an InputError is the expected answer to a bad file, anything else (a crash,
// a hang, an abort, another exception, an allocation past the fuzzer's limit) is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "voxroad/error.hpp"

namespace voxroad::fuzz {

/// A per-process scratch folder under the temporary directory.
inline std::string scratchDir() {
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    const std::filesystem::path d = std::filesystem::path(tmp && *tmp ? tmp : "/tmp") /
                                    ("voxroad_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d.string();
  }();
  return dir;
}

/// Writes bytes to scratchDir()/name and returns the path.
inline std::string writeInput(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::string path = scratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs `read`, taking an InputError as the expected outcome.
template <typename Read>
void expectOnlyInputErrors(Read read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

}  // namespace voxroad::fuzz
