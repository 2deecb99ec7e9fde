#include "voxroad/roadmap/roadmap.hpp"

#include "voxroad/grid/free_components.hpp"

#include <algorithm>
#include <mutex>
#include <utility>

#include "graph/region_edges.hpp"
#include "roadmap/lazy_grids.hpp"

namespace voxroad {

void RoadmapContent::setMapFrom(const OccupancyGrid& grid) {
  map.frame = grid.frame();
  occupancy_bits = packOccupancy(grid);
}

struct Roadmap::IndexOnce {
  std::once_flag built;
  VoxelRegionIndex index;
};

Roadmap::Roadmap(RoadmapContent content) {
  adopt(content);
  components_ = connectedComponents(*graph_);
}

Roadmap::Roadmap(RoadmapContent content, ComponentLabels components, Derived) {
  adopt(content);
  VOXROAD_ASSERT(components.component.size() == regions_.size(), "labels of other regions");
  components_ = std::move(components);
}

const VoxelRegionIndex& Roadmap::index() const {
  VOXROAD_ASSERT(has_grids_, "the roadmap was loaded without its grids: it has no index");
  std::call_once(index_->built,
                 [this] { index_->index = VoxelRegionIndex(regions_, map_.frame.voxelCount()); });
  return index_->index;
}

void Roadmap::checkContent(const RoadmapContent& content) {
  const VoxelFrame& frame = content.map.frame;
  const std::size_t voxels = frame.voxelCount();
  if (voxels == 0) throwInputError("Roadmap: the map has no voxels");
  if (content.occupancy_bits.size() != (voxels + 63) / 64) {
    throwInputError("Roadmap: ", content.occupancy_bits.size(), " occupancy words for ", voxels,
                    " voxels; expected ", (voxels + 63) / 64);
  }
  const std::size_t n = content.regions.size();
  std::size_t with_grids = 0;
  for (std::size_t id = 0; id < n; ++id) {
    const Region& r = content.regions[id];
    if (!frame.inside(r.box.lo) || !frame.inside(r.box.hi)) {
      throwInputError("Roadmap: the box of region ", id, " leaves the map");
    }
    if (frame.isPlanar() && !isPrism(r.polytope)) {
      throwInputError("Roadmap: region ", id,
                      " of a 2D map is not a prism over its layer (a row mixes z with x or y)");
    }
    if (!r.voxels.empty()) ++with_grids;
  }
  if (with_grids != 0 && with_grids != n) {
    throwInputError("Roadmap: ", with_grids, " of ", n,
                    " regions have their convex grid; all or none must");
  }
  if (content.bridge_regions && *content.bridge_regions > n) {
    throwInputError("Roadmap: ", *content.bridge_regions, " bridge regions of ", n, " regions");
  }
  for (std::size_t i = 0; i < content.edges.size(); ++i) {
    const RegionEdgeRecord& e = content.edges[i];
    if (!(e.u < e.v && e.v < n)) {
      throwInputError("Roadmap: edge ", i, " has endpoints (", e.u, ", ", e.v,
                      "); need u < v < region count ", n);
    }
    if (i > 0) {
      const RegionEdgeRecord& p = content.edges[i - 1];
      if (!(std::make_pair(p.u, p.v) < std::make_pair(e.u, e.v))) {
        throwInputError("Roadmap: edge ", i, " is out of order or a duplicate");
      }
    }
  }
}

void Roadmap::adopt(RoadmapContent& content) {
  checkContent(content);
  const std::size_t n = content.regions.size();
  std::size_t with_grids = 0;
  for (const Region& r : content.regions)
    with_grids += r.voxels.empty() ? 0 : 1;
  map_ = std::move(content.map);
  occupancy_bits_ = std::move(content.occupancy_bits);
  decomposition_ = content.decomposition;
  cover_ = content.cover;
  graph_options_ = content.graph;
  if (graph_options_) graph_options_->threads = GraphOptions{}.threads;
  bridge_regions_ = content.bridge_regions;
  has_grids_ = n == 0 || with_grids == n;
  index_ = std::make_unique<IndexOnce>();
  if (!has_grids_) box_index_ = RegionBoxIndex(map_.frame, content.regions);
  // Filled in place: Boost's adjacency_list has no move constructor.
  graph_ = std::make_unique<RegionGraph>();
  assignRegionGraph(n, content.edges, *graph_);
  regions_ = std::move(content.regions);
  writer_ = std::move(content.writer);
  cubic_tiles_ = content.cubic_tiles;
}

Roadmap::Roadmap(const Roadmap& other)
    : map_(other.map_),
      occupancy_bits_(other.occupancy_bits_),
      decomposition_(other.decomposition_),
      cover_(other.cover_),
      graph_options_(other.graph_options_),
      bridge_regions_(other.bridge_regions_),
      regions_(other.regions_),
      graph_(std::make_unique<RegionGraph>(*other.graph_)),
      index_(std::make_unique<IndexOnce>()),
      box_index_(other.box_index_),
      lazy_grids_(other.lazy_grids_),
      components_(other.components_),
      has_grids_(other.has_grids_),
      writer_(other.writer_),
      cubic_tiles_(other.cubic_tiles_) {}

Roadmap& Roadmap::operator=(const Roadmap& other) {
  if (this != &other) *this = Roadmap(other);
  return *this;
}

Roadmap::Roadmap(Roadmap&&) noexcept = default;
Roadmap& Roadmap::operator=(Roadmap&&) noexcept = default;
Roadmap::~Roadmap() = default;

std::vector<int> Roadmap::regionsHolding(std::size_t linear) const {
  VOXROAD_ASSERT(linear < map_.frame.voxelCount(), "voxel index outside the map");
  std::vector<int> ids;
  if (has_grids_) {
    for (const std::uint32_t r : index().regionsAt(linear))
      ids.push_back(static_cast<int>(r));
    return ids;
  }
  if (!lazy_grids_) {
    throwInputError("Roadmap: its regions have no grids, so no region holds a voxel's grid");
  }
  const Voxel v = map_.frame.voxelOfIndex(linear);
  return lazy_grids_->holding(*this, box_index_.overlapping(VoxelBox{v, v}, regions_), linear);
}

OccupancyGrid Roadmap::occupancyGrid() const {
  return unpackOccupancy(map_.frame, occupancy_bits_);
}

std::vector<RegionEdgeRecord> Roadmap::edges() const {
  std::vector<RegionEdgeRecord> out;
  out.reserve(boost::num_edges(*graph_));
  for (auto [it, end] = boost::edges(*graph_); it != end; ++it) {
    auto u = static_cast<std::uint32_t>(boost::source(*it, *graph_));
    auto v = static_cast<std::uint32_t>(boost::target(*it, *graph_));
    if (u > v) std::swap(u, v);
    out.push_back({u, v, (*graph_)[*it]});
  }
  // The graph keeps its edges in the order they were given, which is sorted for every graph a
  // build or a file makes: then the check is all the sort costs.
  const auto byEnds = [](const RegionEdgeRecord& a, const RegionEdgeRecord& b) {
    return std::make_pair(a.u, a.v) < std::make_pair(b.u, b.v);
  };
  if (!std::is_sorted(out.begin(), out.end(), byEnds)) std::sort(out.begin(), out.end(), byEnds);
  return out;
}

RoadmapContent Roadmap::content() const {
  RoadmapContent c;
  c.map = map_;
  c.occupancy_bits = occupancy_bits_;
  c.decomposition = decomposition_;
  c.cover = cover_;
  c.graph = graph_options_;
  c.bridge_regions = bridge_regions_;
  c.regions = regions_;
  c.edges = edges();
  c.writer = writer_;
  c.cubic_tiles = cubic_tiles_;
  return c;
}

}  // namespace voxroad
