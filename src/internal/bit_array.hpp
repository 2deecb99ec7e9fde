/// @file
/// Bit arrays as vectors of 64-bit words: bit i is bit i % 64 of word i / 64.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace voxroad {

inline bool testBit(const std::vector<std::uint64_t>& bits, std::uint64_t i) {
  return (bits[i / 64] >> (i % 64)) & 1U;
}

inline void setBit(std::vector<std::uint64_t>& bits, std::uint64_t i) {
  bits[i / 64] |= std::uint64_t{1} << (i % 64);
}

/// Calls f(w, mask) for each word w that holds bits first..last (inclusive), with the mask of
/// those bits in it (all ones for the words in between).
template <class F>
void forEachWordOfRange(std::uint64_t first, std::uint64_t last, F&& f) {
  const std::uint64_t w0 = first >> 6;
  const std::uint64_t w1 = last >> 6;
  const std::uint64_t head = ~std::uint64_t{0} << (first & 63);
  const std::uint64_t tail = ~std::uint64_t{0} >> (63 - (last & 63));
  if (w0 == w1) {
    f(w0, head & tail);
    return;
  }
  f(w0, head);
  for (std::uint64_t w = w0 + 1; w < w1; ++w)
    f(w, ~std::uint64_t{0});
  f(w1, tail);
}

/// Sets bits first..last (inclusive), a word at a time.
inline void setBits(std::vector<std::uint64_t>& bits, std::uint64_t first, std::uint64_t last) {
  forEachWordOfRange(first, last,
                     [&bits](std::uint64_t w, std::uint64_t mask) { bits[w] |= mask; });
}

/// Sets bits first..last (inclusive), a word at a time, atomically: other threads may set other
/// bits of the same words (bits are only ever set, so a whole word is stored). A word whose bits
/// are set already is only read, so that threads setting the same bits (overlapping regions)
/// do not take its cache line from each other.
inline void setBitsAtomically(std::vector<std::uint64_t>& bits, std::uint64_t first,
                              std::uint64_t last) {
  forEachWordOfRange(first, last, [&bits](std::uint64_t w, std::uint64_t mask) {
    std::uint64_t* word = &bits[w];
    if ((__atomic_load_n(word, __ATOMIC_RELAXED) & mask) == mask) return;
    if (mask == ~std::uint64_t{0}) {
      __atomic_store_n(word, mask, __ATOMIC_RELAXED);
    } else {
      __atomic_fetch_or(word, mask, __ATOMIC_RELAXED);
    }
  });
}

/// Sets bits first..last (inclusive), a word at a time, and returns how many were clear.
inline std::uint64_t setBitsCountingClear(std::vector<std::uint64_t>& bits, std::uint64_t first,
                                          std::uint64_t last) {
  std::uint64_t count = 0;
  forEachWordOfRange(first, last, [&](std::uint64_t w, std::uint64_t mask) {
    const std::uint64_t clear = mask & ~bits[w];
    bits[w] |= mask;
    // Whole words are mostly all clear or all set: no bit count for them.
    count += clear == 0 || clear == ~std::uint64_t{0}
                 ? clear & 64
                 : static_cast<std::uint64_t>(__builtin_popcountll(clear));
  });
  return count;
}

/// How many of bits first..last (inclusive, first <= last) are clear, a word at a time.
inline std::uint64_t countClearBits(const std::vector<std::uint64_t>& bits, std::uint64_t first,
                                    std::uint64_t last) {
  std::uint64_t count = 0;
  forEachWordOfRange(first, last, [&](std::uint64_t w, std::uint64_t mask) {
    count += static_cast<std::uint64_t>(__builtin_popcountll(mask & ~bits[w]));
  });
  return count;
}

/// The first set bit in [first, end), a word at a time; none if all are clear.
inline std::optional<std::uint64_t> firstSetBit(const std::vector<std::uint64_t>& bits,
                                                std::uint64_t first, std::uint64_t end) {
  for (std::uint64_t i = first; i < end;) {
    const std::uint64_t word = bits[i / 64] >> (i % 64);
    const std::uint64_t left = 64 - i % 64;
    if (word != 0) {
      const std::uint64_t at = i + static_cast<std::uint64_t>(__builtin_ctzll(word));
      if (at < end) return at;
      return std::nullopt;
    }
    i += left;
  }
  return std::nullopt;
}

}  // namespace voxroad
