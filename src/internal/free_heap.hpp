/// @file
/// Returning the heap's free memory to the system between the build's stages.
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace voxroad {

/// Gives the free pages of every malloc arena back to the system (glibc's malloc_trim; nothing
/// elsewhere). The cover's threads free many blocks of every size, and glibc keeps them in
/// their arenas: on the nav2 warehouse that was 340 MB of resident memory held through the
/// later stages. A few milliseconds a call.
inline void releaseFreeHeap() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace voxroad
