#include "heap_pages.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace voxroad::cli {

void adviseHugePagesForHeap(std::size_t bytes) {
#if defined(__linux__) && defined(__GLIBC__) && defined(MADV_HUGEPAGE)
  constexpr std::size_t kMaxBytes = std::size_t{1} << 30;
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables != nullptr && std::strstr(tunables, "glibc.malloc.hugetlb") != nullptr) return;
  if (bytes > kMaxBytes) bytes = kMaxBytes;
  // Blocks up to 32 MiB (glibc's largest threshold) come from the heap and, once freed, stay
  // there for reuse; larger ones are mapped on their own as before. One arena for all threads,
  // so that the workers' blocks come from the advised heap too.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(2 * kMaxBytes - 1));
  mallopt(M_ARENA_MAX, 1);
  // Grow the heap (not a mapping of its own) by `bytes` and give the block back: it becomes the
  // heap's free top, which later allocations are carved from.
  mallopt(M_MMAP_MAX, 0);
  void* block = std::malloc(bytes);
  mallopt(M_MMAP_MAX, 65536);
  if (block == nullptr) return;
  const auto lo = (reinterpret_cast<std::uintptr_t>(block) + kHugePage - 1) & ~(kHugePage - 1);
  std::free(block);
  const auto hi = reinterpret_cast<std::uintptr_t>(sbrk(0)) & ~(kHugePage - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);  // advice only
#else
  (void)bytes;
#endif
}

}  // namespace voxroad::cli
