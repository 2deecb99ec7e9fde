// The float next to a float, towards -infinity or +infinity: std::nextafter's value, computed
// from the bits for a finite float (the library call cost a tenth of a query engine's set-up,
// which rounds every arc's box outwards to floats).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace voxroad {

/// std::nextafter(f, -infinity).
inline float floatBelow(float f) {
  if (!std::isfinite(f)) return std::nextafter(f, -std::numeric_limits<float>::infinity());
  if (f == 0.0f) return -std::numeric_limits<float>::denorm_min();
  std::uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof bits);
  bits = f > 0.0f ? bits - 1 : bits + 1;  // the magnitude one step down, or up
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

/// std::nextafter(f, +infinity).
inline float floatAbove(float f) {
  return -floatBelow(-f);
}

}  // namespace voxroad
