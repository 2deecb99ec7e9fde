// Internal: the builder's way to make a Roadmap from component labels it derived itself
// (incrementally, with the connectivity bridges), without deriving them a second time;
// the loader's way to hand a roadmap loaded without its grids the file's grid blocks.
#pragma once

#include <memory>
#include <utility>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::detail {

struct RoadmapAccess {
  /// `components` must be those of content.regions and content.edges (asserted by size only).
  static Roadmap assemble(RoadmapContent content, ComponentLabels components) {
    return Roadmap(std::move(content), std::move(components), Roadmap::Derived{});
  }
  /// Gives a roadmap loaded without its grids the file's grid blocks (roadmap/lazy_grids.hpp).
  static void keepGridBlocks(Roadmap& roadmap, std::shared_ptr<const LazyGrids> grids) {
    VOXROAD_ASSERT(!roadmap.has_grids_, "a roadmap with grids needs no grid blocks");
    roadmap.lazy_grids_ = std::move(grids);
  }
};

}  // namespace voxroad::detail
