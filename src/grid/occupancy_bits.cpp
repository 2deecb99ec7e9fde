#include "voxroad/grid/occupancy_bits.hpp"

#include <utility>

#include "voxroad/error.hpp"
#include "voxroad/grid/free_components.hpp"

namespace voxroad {
namespace {

void checkBox(const VoxelFrame& frame, const VoxelBox& box) {
  if (!frame.inside(box.lo) || !frame.inside(box.hi) || box.lo.x > box.hi.x ||
      box.lo.y > box.hi.y || box.lo.z > box.hi.z) {
    throwInputError("OccupancyBits: the box [", box.lo.x, ", ", box.lo.y, ", ", box.lo.z, "] .. [",
                    box.hi.x, ", ", box.hi.y, ", ", box.hi.z, "] is empty or not inside the ",
                    frame.dims().x(), " x ", frame.dims().y(), " x ", frame.dims().z(), " map");
  }
}

}  // namespace

OccupancyBits::OccupancyBits(const OccupancyGrid& grid)
    : frame_(grid.frame()), words_(packOccupancy(grid)) {}

OccupancyBits::OccupancyBits(const VoxelFrame& frame, std::vector<std::uint64_t> words)
    : frame_(frame), words_(std::move(words)) {
  const std::size_t voxels = frame_.voxelCount();
  if (words_.size() != (voxels + 63) / 64) {
    throwInputError("OccupancyBits: ", words_.size(), " words of bits for ", voxels,
                    " voxels, which need ", (voxels + 63) / 64);
  }
  if (voxels % 64 != 0 && (words_.back() >> (voxels % 64)) != 0) {
    throwInputError("OccupancyBits: a bit past the last of the ", voxels, " voxels is set");
  }
}

OccupancyGrid OccupancyBits::crop(const VoxelBox& box) const {
  checkBox(frame_, box);
  OccupancyGrid out(box.hi.x - box.lo.x + 1, box.hi.y - box.lo.y + 1, box.hi.z - box.lo.z + 1,
                    frame_.resolutionM(), frame_.minCornerOf(box.lo));
  std::uint8_t* cells = out.cells().data();
  for (int z = box.lo.z; z <= box.hi.z; ++z) {
    for (int y = box.lo.y; y <= box.hi.y; ++y) {
      const std::size_t from = frame_.linearIndex(Voxel{box.lo.x, y, z});
      for (int x = 0; x <= box.hi.x - box.lo.x; ++x, ++cells)
        *cells = occupied(from + static_cast<std::size_t>(x)) ? kOccupied : kFree;
    }
  }
  if (frame_.isPlanar()) out.markPlanar();
  return out;
}

std::size_t OccupancyBits::countFree(const VoxelBox& box) const {
  checkBox(frame_, box);
  std::size_t free = 0;
  for (int z = box.lo.z; z <= box.hi.z; ++z) {
    for (int y = box.lo.y; y <= box.hi.y; ++y) {
      const std::size_t from = frame_.linearIndex(Voxel{box.lo.x, y, z});
      for (int x = 0; x <= box.hi.x - box.lo.x; ++x)
        free += occupied(from + static_cast<std::size_t>(x)) ? 0 : 1;
    }
  }
  return free;
}

}  // namespace voxroad
