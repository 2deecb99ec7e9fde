/// @file
/// Fixed-capacity scratch storage that lives on the stack for up to N elements and falls back to
/// the heap beyond: the hot paths (LP rows, a waypoint's polytope pair) are small, large inputs
/// stay correct.
#pragma once

#include <cstddef>
#include <vector>

#include "voxroad/error.hpp"

namespace voxroad {

template <typename T, int N>
class SmallBuffer {
 public:
  explicit SmallBuffer(int size) {
    VOXROAD_ASSERT(size >= 0, "SmallBuffer: negative size");
    if (size > N) {
      heap_.resize(static_cast<std::size_t>(size));
      data_ = heap_.data();
    }
  }
  SmallBuffer(const SmallBuffer&) = delete;
  SmallBuffer& operator=(const SmallBuffer&) = delete;

  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](int i) { return data_[i]; }
  const T& operator[](int i) const { return data_[i]; }

 private:
  T stack_[N];
  std::vector<T> heap_;
  T* data_ = stack_;
};

}  // namespace voxroad
