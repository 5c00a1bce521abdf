#include "core/allocator.h"

#include <malloc.h>

#include <climits>
#include <cstdlib>

namespace tristereo {

void keep_freed_memory_for_reuse() {
  // No mmap'd chunks: large blocks come from the heap (a thread arena that cannot hold one falls
  // back to the main arena) and are reused; never trim the heap's top.
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, INT_MAX);
}

std::string tunables_with_huge_pages(const char* current) {
  const std::string now = current ? current : "";
  if (now.find("glibc.malloc.hugetlb=") != std::string::npos) return "";
  return now.empty() ? "glibc.malloc.hugetlb=1" : now + ":glibc.malloc.hugetlb=1";
}

bool ask_for_huge_pages() {
  const std::string tunables = tunables_with_huge_pages(std::getenv("GLIBC_TUNABLES"));
  return !tunables.empty() && setenv("GLIBC_TUNABLES", tunables.c_str(), 1) == 0;
}

}  // namespace tristereo
