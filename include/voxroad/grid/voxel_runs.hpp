/// @file
/// VoxelRuns: a set of linear voxel indices held as runs of consecutive indices.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <iterator>
#include <vector>

namespace voxroad {

/// A set of linear voxel indices (OccupancyGrid::linearIndex) in increasing order, held as
/// maximal runs of consecutive indices. A region's convex grid is a few runs per map row of its
/// box: 8 bytes a run where a list of indices takes 4 bytes a voxel (docs/architecture.md,
/// *Region grids*).
///
/// Invariant: the runs are sorted, non-empty, and neither overlap nor touch (a run never starts
/// at the end of the one before), so two sets are equal exactly when their runs are.
class VoxelRuns {
 public:
  /// Indices first, first + 1, ..., first + count - 1.
  struct Run {
    std::uint32_t first = 0;
    std::uint32_t count = 0;

    std::uint64_t end() const { return std::uint64_t{first} + count; }
    bool operator==(const Run& o) const { return first == o.first && count == o.count; }
  };

  /// The indices in increasing order.
  class const_iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = std::uint32_t;
    using difference_type = std::ptrdiff_t;
    using pointer = const std::uint32_t*;
    using reference = std::uint32_t;

    const_iterator() = default;
    std::uint32_t operator*() const { return run_->first + offset_; }
    const_iterator& operator++() {
      if (++offset_ == run_->count) {
        ++run_;
        offset_ = 0;
      }
      return *this;
    }
    const_iterator operator++(int) {
      const_iterator before = *this;
      ++*this;
      return before;
    }
    bool operator==(const const_iterator& o) const {
      return run_ == o.run_ && offset_ == o.offset_;
    }
    bool operator!=(const const_iterator& o) const { return !(*this == o); }

   private:
    friend class VoxelRuns;
    const_iterator(const Run* run, std::uint32_t offset) : run_(run), offset_(offset) {}
    const Run* run_ = nullptr;
    std::uint32_t offset_ = 0;
  };

  VoxelRuns() = default;
  /// The set of `sorted` (asserted strictly increasing).
  VoxelRuns(std::initializer_list<std::uint32_t> sorted);
  static VoxelRuns fromSorted(const std::vector<std::uint32_t>& sorted);

  /// Adds `index`, which must be larger than back() (asserted).
  void push_back(std::uint32_t index) {
    if (!runs_.empty() && index == runs_.back().end()) {
      ++runs_.back().count;
      ++size_;
      return;
    }
    appendRun(index, 1);
  }
  /// Adds the run [first, first + count), which must lie above back() (asserted); count 0 adds
  /// nothing. A run that starts at back() + 1 extends the last one.
  void appendRun(std::uint32_t first, std::uint32_t count);

  std::size_t size() const { return size_; }  ///< the number of indices
  bool empty() const { return size_ == 0; }
  std::uint32_t front() const { return runs_.front().first; }  ///< the smallest (not empty)
  std::uint32_t back() const {                                 ///< the largest (not empty)
    return runs_.back().first + runs_.back().count - 1;
  }
  const std::vector<Run>& runs() const { return runs_; }

  const_iterator begin() const { return const_iterator(runs_.data(), 0); }
  const_iterator end() const { return const_iterator(runs_.data() + runs_.size(), 0); }
  /// The first index >= `index` (end() if none), by a binary search over the runs.
  const_iterator lowerBound(std::uint64_t index) const;
  bool contains(std::uint64_t index) const;

  /// f(first, count) for every run, in order.
  template <class F>
  void forEachRun(F&& f) const {
    for (const Run& r : runs_)
      f(r.first, r.count);
  }
  /// f(first, count) for the parts of the runs that lie in one row of `row_voxels` indices (a
  /// map row when it is the map's x size): a run that goes on from one row to the next is split
  /// there. The parts from index `from` on, in order (the first one cut at `from`); f returns
  /// false to stop.
  template <class F>
  void forEachRowPart(std::uint64_t row_voxels, F&& f, std::uint64_t from = 0) const {
    for (auto run = firstRunEndingAfter(from); run != runs_.end(); ++run) {
      for (std::uint64_t v = std::max<std::uint64_t>(run->first, from); v < run->end();) {
        const std::uint64_t part = std::min(run->end() - v, row_voxels - v % row_voxels);
        if (!f(static_cast<std::uint32_t>(v), static_cast<std::uint32_t>(part))) return;
        v += part;
      }
    }
  }

  std::vector<std::uint32_t> toVector() const;
  void clear() {
    runs_.clear();
    size_ = 0;
  }
  void shrink_to_fit() { runs_.shrink_to_fit(); }
  /// Heap bytes held (the runs' capacity).
  std::size_t heapBytes() const { return runs_.capacity() * sizeof(Run); }

  bool operator==(const VoxelRuns& o) const { return size_ == o.size_ && runs_ == o.runs_; }
  bool operator!=(const VoxelRuns& o) const { return !(*this == o); }

 private:
  /// The first run whose end is above `index` (it holds index or starts above it).
  std::vector<Run>::const_iterator firstRunEndingAfter(std::uint64_t index) const {
    return std::upper_bound(runs_.begin(), runs_.end(), index,
                            [](std::uint64_t i, const Run& r) { return i < r.end(); });
  }

  std::vector<Run> runs_;
  std::size_t size_ = 0;
};

}  // namespace voxroad
