#include "voxroad/grid/voxel_runs.hpp"

#include <algorithm>

#include "voxroad/error.hpp"

namespace voxroad {

VoxelRuns::VoxelRuns(std::initializer_list<std::uint32_t> sorted) {
  for (const std::uint32_t v : sorted)
    push_back(v);
}

VoxelRuns VoxelRuns::fromSorted(const std::vector<std::uint32_t>& sorted) {
  VoxelRuns out;
  for (const std::uint32_t v : sorted)
    out.push_back(v);
  return out;
}

void VoxelRuns::appendRun(std::uint32_t first, std::uint32_t count) {
  if (count == 0) return;
  VOXROAD_ASSERT(std::uint64_t{first} + count <= (std::uint64_t{1} << 32),
                 "a voxel run ends past 2^32");
  if (!runs_.empty()) {
    VOXROAD_ASSERT(first >= runs_.back().end(), "voxel runs are appended in increasing order");
    if (first == runs_.back().end()) {
      runs_.back().count += count;
      size_ += count;
      return;
    }
  }
  runs_.push_back(Run{first, count});
  size_ += count;
}

VoxelRuns::const_iterator VoxelRuns::lowerBound(std::uint64_t index) const {
  const auto it = firstRunEndingAfter(index);
  if (it == runs_.end()) return end();
  const std::uint32_t offset =
      index > it->first ? static_cast<std::uint32_t>(index - it->first) : 0;
  return const_iterator(runs_.data() + (it - runs_.begin()), offset);
}

bool VoxelRuns::contains(std::uint64_t index) const {
  const auto it = firstRunEndingAfter(index);
  return it != runs_.end() && it->first <= index;
}

std::vector<std::uint32_t> VoxelRuns::toVector() const {
  std::vector<std::uint32_t> out;
  out.reserve(size_);
  for (const Run& r : runs_) {
    for (std::uint32_t k = 0; k < r.count; ++k)
      out.push_back(r.first + k);
  }
  return out;
}

}  // namespace voxroad
