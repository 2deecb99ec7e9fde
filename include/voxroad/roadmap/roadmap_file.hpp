/// @file
/// The roadmap file (.vrm): a versioned little-endian binary format with a trailing FNV-1a 64
/// checksum, documented byte by byte in docs/roadmap-format.md.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Version written by saveRoadmap and the newest one loadRoadmap reads (it reads every older
/// one too; version 1 has no cover options, versions 1-2 record only a sphere radius, versions
/// 1-3 have no 2D maps, versions 1-4 store every row as numbers and every grid as a voxel list
/// in one checksummed block, versions 1-5 do not record the graph options and the bridge count,
/// versions 1-6 have no contact edges, the tiles of versions 5-7 were cubes).
inline constexpr std::uint32_t kRoadmapFormatVersion = 8;

/// Writes `roadmap` to `path` (overwriting it), its sections deflated on `threads` threads (0:
/// every hardware thread); the bytes do not depend on the number.
/// @throws InputError naming the path if the file cannot be written, if the roadmap was loaded
/// without its grids (RoadmapLoadOptions::keep_voxels = false) or a region has no grid voxels;
/// or if threads < 0.
void saveRoadmap(const Roadmap& roadmap, const std::string& path, int threads = 1);

/// The format version of a roadmap file, from its first 12 bytes.
/// @throws InputError as loadRoadmap does for a missing file, a wrong magic or a newer version.
std::uint32_t roadmapFileVersion(const std::string& path);

/// What loadRoadmap keeps of a file.
struct RoadmapLoadOptions {
  /// Keep every region's convex grid (Region::voxels); the voxel -> region index is then built
  /// on its first use (Roadmap::index). false: the grids are still read and checked, but every
  /// Region::voxels is left empty, the index is not built and Roadmap::hasGrids() is false, so
  /// Roadmap::locate tests every region's box instead; RoadmapQuery and saveRoadmap refuse such a
  /// roadmap. For users of the polytopes, the graph and the occupancy only: on large maps the grids
  /// and the index are most of a loaded roadmap (MovingAI BC1: 174 M grid voxels, about 1.4 GB).
  bool keep_voxels = true;
  /// When set, called with the map and its occupancy bits (RoadmapContent::occupancy_bits) as
  /// soon as they are read: for a file of version 5 on before its regions, edges and grids are
  /// read. An exception it throws ends the load (a query tool rejects a point outside the map
  /// or in an occupied voxel before it reads the rest of a large file).
  std::function<void(const MapInfo& map, const std::vector<std::uint64_t>& occupancy_bits)>
      after_occupancy;
};

/// Reads a roadmap written by saveRoadmap and derives its graph and components (the voxel index
/// on first use). Validates the whole file before returning, grids included; never
/// returns a partial roadmap.
/// @throws InputError naming the path and the problem (missing file, wrong magic, a newer
/// version, truncation, out-of-range counts or indices, unsorted voxels, non-finite numbers,
/// non-unit normals, bad edge endpoints, checksum mismatch).
/// @param version when set, receives the file's format version.
/// @param options what to keep (default: everything).
[[nodiscard]] Roadmap loadRoadmap(const std::string& path, std::uint32_t* version = nullptr,
                                  const RoadmapLoadOptions& options = {});

/// The parts of a roadmap file, grids included, checked as loadRoadmap checks them, without
/// the graph and the index a Roadmap derives: for a caller that makes a new roadmap from them
/// (updateRoadmap), at about half the memory and time of loadRoadmap.
/// @throws InputError as loadRoadmap does.
[[nodiscard]] RoadmapContent loadRoadmapContent(const std::string& path,
                                                std::uint32_t* version = nullptr);

}  // namespace voxroad
