// The roadmap file tests' common parts (versions 5-6 and 1-4): a small roadmap with every option
// set, file bytes in and out, and the check that a bad file is an error naming it.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "graph/graph_test_maps.hpp"
#include "voxroad/error.hpp"
#include "voxroad/roadmap/roadmap_file.hpp"

namespace voxroad::test {

using Bytes = std::vector<std::uint8_t>;

/// A roadmap of 70 regions on a random map, with a cylinder body, a source, the free unknown
/// policy and cover options other than the defaults, so that every field's round trip shows.
inline Roadmap fileTestRoadmap() {
  const OccupancyGrid grid = graphTestMap(7, 16, 11, 9, 0.08);
  RoadmapContent rm;
  rm.setMapFrom(grid);
  rm.map.robot = RobotBody::cylinder(0.15, 0.4);
  rm.map.source = "random map seed 7";
  rm.map.unknown_policy = UnknownPolicy::kFree;
  rm.decomposition.max_expansions = 36;
  CoverOptions cover;
  cover.decomposition = rm.decomposition;
  cover.seeding = SeedingStrategy::kScanOrder;
  cover.legacy_candidates = true;
  cover.legacy_max_expansions = 20;
  cover.centre_repair_expansions = 5;
  cover.centre_coverage_goal = 0.99;
  cover.tile_voxels = 16;
  rm.cover = cover;
  GraphOptions graph;
  graph.min_overlap_radius_m = 2e-6;
  rm.graph = graph;
  rm.regions = graphTestRegions(grid, 7, 70);
  rm.bridge_regions = 3;
  rm.edges = confirmedEdges(grid, rm.regions);
  return Roadmap(std::move(rm));
}

inline Bytes readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void writeBytes(const std::string& path, const Bytes& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

inline RoadmapLoadOptions withoutVoxels() {
  RoadmapLoadOptions o;
  o.keep_voxels = false;
  return o;
}

/// Loading `path` fails with an InputError naming it and containing `problem`: with the grids,
/// and (unless `lean_too` is false: a problem inside the grids) without them.
inline void expectLoadError(const std::string& path, const std::string& problem,
                            bool lean_too = true) {
  for (const bool keep : {true, false}) {
    if (!keep && !lean_too) continue;
    RoadmapLoadOptions options;
    options.keep_voxels = keep;
    try {
      (void)loadRoadmap(path, nullptr, options);
      ADD_FAILURE() << "loaded a bad file (keep_voxels " << keep
                    << "), expected an error containing '" << problem << "'";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find(problem), std::string::npos) << what;
    }
  }
}

/// Every prefix of `bytes` of a list of lengths (the first `head`, 60 spread over the file, the
/// last 60) fails to load both ways, with an error naming the file (written at `path`).
inline void expectEveryTruncationFails(const Bytes& bytes, const std::string& path,
                                       std::size_t head) {
  std::vector<std::size_t> lengths;
  for (std::size_t n = 0; n < head && n < bytes.size(); ++n)
    lengths.push_back(n);
  for (std::size_t i = 0; i < 60; ++i)
    lengths.push_back(bytes.size() * i / 60);
  for (std::size_t n = 1; n <= 60 && n <= bytes.size(); ++n)
    lengths.push_back(bytes.size() - n);
  for (const std::size_t n : lengths) {
    writeBytes(path, Bytes(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n)));
    for (const RoadmapLoadOptions& options : {RoadmapLoadOptions{}, withoutVoxels()}) {
      try {
        (void)loadRoadmap(path, nullptr, options);
        ADD_FAILURE() << "loaded a file truncated to " << n << " bytes";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
    }
  }
}

}  // namespace voxroad::test
