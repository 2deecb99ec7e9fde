// Transparent huge pages for the first part of the process heap.
#pragma once

#include <cstddef>

namespace voxroad::cli {

/// Fresh memory costs one page fault per 4 KiB page; on virtual machines a fault takes several
/// microseconds (about 12 us on the 2 vCPU benchmark VM), which was a third of a forest map's
/// build. glibc backs its heap with transparent huge pages when the process starts with
/// GLIBC_TUNABLES=glibc.malloc.hugetlb=1; this does the same from inside the process for the
/// first `bytes` of the heap (at most 1 GiB): it grows the heap once, keeps it (freed memory is
/// reused instead of returned) and advises it for huge pages. Untouched pages cost nothing.
/// No effect where the kernel's THP setting is "never", without glibc, or when the tunable is set.
void adviseHugePagesForHeap(std::size_t bytes);

/// What the tool advises at start and again after giving freed memory back (resetPeakRss).
constexpr std::size_t kAdvisedHeapBytes = std::size_t{1} << 30;

}  // namespace voxroad::cli
