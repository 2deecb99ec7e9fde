/// @file
/// Export of the regions for Drake: a YAML file that pydrake's LoadIrisRegionsYamlFile (and
/// C++ `yaml::LoadYamlFile<IrisRegions>`) reads as a name -> HPolyhedron map, and a JSON file
/// with the region graph's edges. Formats: docs/exports.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad {

/// Options of writeDrake.
struct DrakeOptions {
  /// Also write the edges JSON (writeRegionEdgesJson) to this path; empty: no edges file.
  std::string edges_path;
  /// Write only these regions (roadmap ids, ascending, no repeats), such as a RegionCorridor's
  /// (plan/region_corridor.hpp), and only the edges among them. Unset: every region. The names
  /// keep the roadmap ids (regionName(id, region count)); in the edges file, from_index and
  /// to_index are positions in the written list.
  std::optional<std::vector<int>> regions;
};

/// Writes the regions' irredundant polytopes as a Drake IrisRegions YAML file: a mapping from
/// regionName(i, n) to `{ambient_dimension: 3, A: [[ax, ay, az], ...], b: [...]}` in world
/// metres, keys in region order (zero-padded names, so name order is region order). Numbers are
/// written with round-trip precision. An empty roadmap gives an empty mapping `{}`. A 2D roadmap
/// (Roadmap::isPlanar) gives `ambient_dimension: 2` polygons `[[ax, ay], ...]`: its prisms'
/// vertical rows.
/// @throws InputError naming the path (of the YAML or of the edges file) if it cannot be
/// written, or if options.regions is not ascending or holds an id out of range.
void writeDrake(const Roadmap& roadmap, const std::string& path, const DrakeOptions& options = {});

/// Writes the region graph's edges as JSON, each undirected edge in both directions (so
/// 2 * edges entries, sorted by (from, to)), each with the region names and ids, the witness
/// point (a point inside both polytopes), the overlap radius and the length (distance between
/// the interior points), in metres; for a 2D roadmap the witnesses are [x, y] and the file
/// says `"ambient_dimension": 2`. With `regions` (as DrakeOptions::regions), only the edges
/// among those regions, indexed by position in `regions`; the file then also gives the
/// roadmap's region count (`roadmap_region_count`).
/// @throws InputError naming the path if it cannot be written, or as writeDrake for `regions`.
void writeRegionEdgesJson(const Roadmap& roadmap, const std::string& path,
                          const std::vector<int>* regions = nullptr);

}  // namespace voxroad
