// Internal: the builder's way to make a Roadmap from an index and component labels it derived
// itself (incrementally, with the connectivity bridges), without deriving them a second time.
#pragma once

#include <utility>

#include "voxroad/roadmap/roadmap.hpp"

namespace voxroad::detail {

struct RoadmapAccess {
  /// `index` and `components` must be those of content.regions and content.edges (asserted
  /// by size only).
  static Roadmap assemble(RoadmapContent content, VoxelRegionIndex index,
                          ComponentLabels components) {
    return Roadmap(std::move(content), std::move(index), std::move(components), Roadmap::Derived{});
  }
};

}  // namespace voxroad::detail
