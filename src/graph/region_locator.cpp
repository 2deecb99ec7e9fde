#include "voxroad/graph/region_locator.hpp"

#include <algorithm>
#include <optional>

#include "voxroad/error.hpp"

namespace voxroad {

RegionLocator::RegionLocator(const VoxelFrame& frame, const std::vector<Region>& regions,
                             const VoxelRegionIndex* index)
    : frame_(frame), regions_(regions), index_(index) {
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
