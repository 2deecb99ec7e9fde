// Internal: the roadmap file of versions 1 to 4 (docs/roadmap-format.md, "Versions 1 to 4"):
// one checksummed block with every grid as a voxel list and every row as numbers.
#pragma once

#include <cstdint>
#include <string>

#include "roadmap/file_codec.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::file_v4 {

/// The bytes of `roadmap` in format version 4, as saveRoadmap wrote them before version 5: the
/// tests of the reader of older files make their files with it.
file_codec::Bytes encode(const Roadmap& roadmap);

/// Reads a file of version 1 to 4 from all of its bytes (the caller checked the magic and
/// that the version is one of these).
Roadmap decode(const std::string& path, const file_codec::Bytes& bytes, std::uint32_t version,
               const RoadmapLoadOptions& options);

}  // namespace voxroad::file_v4
