#include "internal/float_steps.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace voxroad {
namespace {

// The two steps equal std::nextafter bit for bit (or are both NaN) on the special values and
// on random bit patterns of every exponent.
TEST(FloatSteps, EqualNextafterBitForBit) {
  using L = std::numeric_limits<float>;
  std::vector<float> values = {0.0f,          -0.0f,          L::denorm_min(), -L::denorm_min(),
                               L::min(),      -L::min(),      L::max(),        -L::max(),
                               L::infinity(), -L::infinity(), L::quiet_NaN(),  1.0f,
                               -1.0f,         0.1f,           -1e-30f,         3.0e38f};
  std::mt19937 rng(11);
  for (int i = 0; i < 200000; ++i) {
    const std::uint32_t bits = rng();
    float f = 0.0f;
    std::memcpy(&f, &bits, sizeof f);
    values.push_back(f);
  }
  const auto same = [](float a, float b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::memcmp(&a, &b, sizeof a) == 0;
  };
  for (const float f : values) {
    EXPECT_TRUE(same(floatBelow(f), std::nextafter(f, -L::infinity()))) << f;
    EXPECT_TRUE(same(floatAbove(f), std::nextafter(f, L::infinity()))) << f;
  }
}

}  // namespace
}  // namespace voxroad
