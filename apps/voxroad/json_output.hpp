// The tool's --json outputs, written atomically (a failed write leaves no partial file and
// exits with an error, also on a full disk).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "internal/atomic_file.hpp"

namespace voxroad::cli {

/// Writes `j` (indented by 2) to `path`. @throws InputError naming --json and the path.
inline void writeJsonFile(const nlohmann::json& j, const std::string& path) {
  detail::AtomicFile file(path, "--json", false);
  file.stream() << j.dump(2) << "\n";
  file.commit();
}

}  // namespace voxroad::cli
