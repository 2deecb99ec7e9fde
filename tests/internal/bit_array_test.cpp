#include "internal/bit_array.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace voxroad {
namespace {

// Against a bit at a time, on ranges within a word, across words and over whole words, on
// random bits: the bits set and the count of those that were clear.
TEST(BitArray, SetBitsCountingClearAndSetBitsAtomicallySetTheRange) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<std::uint64_t> bits(6);
    for (std::uint64_t& w : bits)
      w = trial % 3 == 0 ? 0 : trial % 3 == 1 ? ~std::uint64_t{0} : rng();
    std::vector<std::uint64_t> expected = bits;
    const std::uint64_t first = rng() % 384;
    const std::uint64_t last = first + rng() % (384 - first);
    std::uint64_t clear = 0;
    for (std::uint64_t i = first; i <= last; ++i) {
      clear += testBit(expected, i) ? 0 : 1;
      setBit(expected, i);
    }
    std::vector<std::uint64_t> atomically = bits;
    EXPECT_EQ(setBitsCountingClear(bits, first, last), clear) << first << ".." << last;
    EXPECT_EQ(bits, expected) << first << ".." << last;
    setBitsAtomically(atomically, first, last);
    EXPECT_EQ(atomically, expected) << first << ".." << last;
  }
}

}  // namespace
}  // namespace voxroad
