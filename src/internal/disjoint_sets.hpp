/// @file
/// Union-find over ids 0..n-1 in which every set's root is its smallest id (unite attaches the
/// larger root to the smaller), so labels numbered in the order of their roots follow the
/// smallest member of each set.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace voxroad {

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) {
    for (std::size_t i = 0; i < n; ++i)
      parent_[i] = i;
  }
  /// Root (smallest id) of a's set, with path halving.
  std::size_t find(std::size_t a) {
    while (parent_[a] != a) {
      parent_[a] = parent_[parent_[a]];
      a = parent_[a];
    }
    return a;
  }
  /// Joins the sets of a and b; false if they were one set already.
  bool unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent_[std::max(a, b)] = std::min(a, b);
    return true;
  }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace voxroad
