#include "voxroad/graph/region_locator.hpp"

#include <algorithm>
#include <limits>
#include <optional>

#include "voxroad/error.hpp"

namespace voxroad {

RegionBoxIndex::RegionBoxIndex(const VoxelFrame& frame, const std::vector<Region>& regions) {
  for (int k = 0; k < 3; ++k)
    cells_[k] = ((frame.dims()[k] - 1) >> kCellShift) + 1;
  const auto cellOf = [&](int x, int y, int z) {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(cells_.x()) *
               (static_cast<std::size_t>(y) + static_cast<std::size_t>(cells_.y()) * z);
  };
  const auto forCells = [&](const Region& r, const auto& visit) {
    VOXROAD_ASSERT(frame.inside(r.box.lo) && frame.inside(r.box.hi), "region box outside the map");
    for (int z = r.box.lo.z >> kCellShift; z <= r.box.hi.z >> kCellShift; ++z) {
      for (int y = r.box.lo.y >> kCellShift; y <= r.box.hi.y >> kCellShift; ++y) {
        for (int x = r.box.lo.x >> kCellShift; x <= r.box.hi.x >> kCellShift; ++x)
          visit(cellOf(x, y, z));
      }
    }
  };
  const auto cellsOf = [](const Region& r) {
    std::int64_t n = 1;
    n *= (r.box.hi.x >> kCellShift) - (r.box.lo.x >> kCellShift) + 1;
    n *= (r.box.hi.y >> kCellShift) - (r.box.lo.y >> kCellShift) + 1;
    n *= (r.box.hi.z >> kCellShift) - (r.box.lo.z >> kCellShift) + 1;
    return n;
  };
  const std::size_t cell_count = cellOf(0, 0, cells_.z());
  offsets_.assign(cell_count + 1, 0);
  std::vector<char> listed(regions.size(), 0);
  std::uint64_t total = 0;
  for (std::size_t id = 0; id < regions.size(); ++id) {
    const std::int64_t cells = cellsOf(regions[id]);
    if (cells > kMaxCellsPerRegion) {
      large_.push_back(static_cast<std::uint32_t>(id));
      continue;
    }
    total += static_cast<std::uint64_t>(cells);
    if (total > std::numeric_limits<std::uint32_t>::max()) {
      throwInputError("RegionBoxIndex: more than 2^32 (region, cell) pairs (", regions.size(),
                      " regions)");
    }
    listed[id] = 1;
    forCells(regions[id], [&](std::size_t c) { ++offsets_[c + 1]; });
  }
  for (std::size_t c = 0; c < cell_count; ++c)
    offsets_[c + 1] += offsets_[c];
  ids_.resize(offsets_.back());
  std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
  for (std::size_t id = 0; id < regions.size(); ++id) {
    if (!listed[id]) continue;
    forCells(regions[id], [&](std::size_t c) { ids_[fill[c]++] = static_cast<std::uint32_t>(id); });
  }
}

std::vector<int> RegionBoxIndex::overlapping(const VoxelBox& box,
                                             const std::vector<Region>& regions) const {
  std::vector<int> found;
  for (int z = box.lo.z >> kCellShift; z <= box.hi.z >> kCellShift; ++z) {
    for (int y = box.lo.y >> kCellShift; y <= box.hi.y >> kCellShift; ++y) {
      for (int x = box.lo.x >> kCellShift; x <= box.hi.x >> kCellShift; ++x) {
        const std::size_t c =
            static_cast<std::size_t>(x) +
            static_cast<std::size_t>(cells_.x()) *
                (static_cast<std::size_t>(y) + static_cast<std::size_t>(cells_.y()) * z);
        for (std::uint32_t i = offsets_[c]; i < offsets_[c + 1]; ++i) {
          if (regions[ids_[i]].box.overlaps(box)) found.push_back(static_cast<int>(ids_[i]));
        }
      }
    }
  }
  for (const std::uint32_t id : large_) {
    if (regions[id].box.overlaps(box)) found.push_back(static_cast<int>(id));
  }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  return found;
}

RegionLocator::RegionLocator(const VoxelFrame& frame, const std::vector<Region>& regions,
                             const VoxelRegionIndex* index, const RegionBoxIndex* boxes)
    : frame_(frame), regions_(regions), index_(index), boxes_(boxes) {
  VOXROAD_ASSERT(frame.voxelCount() > 0, "locator on an empty map");
  VOXROAD_ASSERT(index == nullptr || index->gridVoxels() == frame.voxelCount(),
                 "index built for a different map");
}

std::vector<int> RegionLocator::locate(const Vec3& p_world, double tol) const {
  std::vector<int> found = candidates(p_world, tol);
  found.erase(std::remove_if(found.begin(), found.end(),
                             [&](int id) {
                               return !regions_[static_cast<std::size_t>(id)].polytope.contains(
                                   p_world, tol);
                             }),
              found.end());
  return found;
}

std::vector<int> RegionLocator::candidates(const Vec3& p_world, double tol) const {
  VOXROAD_ASSERT(tol >= 0.0 && tol < frame_.resolutionM() / 4, "locate tolerance out of range");
  std::vector<int> found;
  // A polytope lies in the union of its grid's closed voxel boxes, so a point within tol of the
  // polytope is within tol of one of those boxes on every axis.
  const std::optional<VoxelBox> near = frame_.voxelsNear(p_world, tol);
  if (!near) return found;
  if (index_ == nullptr) {
    // A region's grid lies in its box: the regions whose box meets `near`, in id order.
    if (boxes_ != nullptr) return boxes_->overlapping(*near, regions_);
    for (std::size_t r = 0; r < regions_.size(); ++r) {
      if (regions_[r].box.overlaps(*near)) found.push_back(static_cast<int>(r));
    }
    return found;
  }
  for (int z = near->lo.z; z <= near->hi.z; ++z) {
    for (int y = near->lo.y; y <= near->hi.y; ++y) {
      for (int x = near->lo.x; x <= near->hi.x; ++x) {
        for (std::uint32_t id : index_->regionsAt(frame_.linearIndex(Voxel{x, y, z})))
          found.push_back(static_cast<int>(id));
      }
    }
  }
  std::sort(found.begin(), found.end());
  found.erase(std::unique(found.begin(), found.end()), found.end());
  return found;
}

VoxelRegionIndex::Span RegionLocator::regionsAt(std::size_t linear) const {
  VOXROAD_ASSERT(index_ != nullptr, "RegionLocator::regionsAt without an index");
  return index_->regionsAt(linear);
}

}  // namespace voxroad
