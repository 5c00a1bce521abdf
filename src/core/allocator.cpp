#include "core/allocator.h"

#include <malloc.h>

#include <climits>

namespace tristereo {

void keep_freed_memory_for_reuse() {
  // No mmap'd chunks: large blocks come from the heap (a thread arena that cannot hold one falls
  // back to the main arena) and are reused; never trim the heap's top.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
}

}  // namespace tristereo
