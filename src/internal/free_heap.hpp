/// @file
/// Returning the heap's free memory to the system between the build's stages.
#pragma once

#include <cstddef>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace voxroad {

/// Gives the free pages of the malloc arenas back to the system (glibc's malloc_trim) when
/// their free blocks, less the releasable top of the heap, exceed `min_bytes`; nothing without
/// glibc. The cover's threads free many blocks of every size and glibc keeps them: on the nav2
/// warehouse 340 MB of resident memory through the later stages. A small map's few free MB are
/// better kept: they are reused at once, where pages given back are faulted in again (about
/// 12 us a page on the benchmark VM; the forest maps' graph stage took 1.4x as long).
inline void releaseFreeHeap(std::size_t min_bytes = std::size_t{128} << 20) {
#if defined(__GLIBC__)
  const struct mallinfo2 info = mallinfo2();
  if (info.fordblks > info.keepcost && info.fordblks - info.keepcost > min_bytes) malloc_trim(0);
#else
  (void)min_bytes;
#endif
}

}  // namespace voxroad
